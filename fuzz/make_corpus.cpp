// Writes the fuzz seed corpora, fuzz/corpus/<target>/, from the project's own serialisers (valid files of
// every format, kept tiny: a C = 1 network) plus a few hand-written edge cases. Usage:
//   cmake --build build/asan --target make_fuzz_corpus && build/asan/fuzz/make_fuzz_corpus fuzz/corpus
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "calib/calib_file.hpp"
#include "drivers/can/canopen.hpp"
#include "calib/kinematics/baxter.hpp"
#include "fuzz/dds_wire.hpp"
#include "import/torch_writer.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/io/npy.hpp"
#include "model/tools/quant/calibration.hpp"
#include "model/runtime/quant/int8_model_file.hpp"
#include "model/tools/quant/quantizer.hpp"
#include "model/base/scene_camera.hpp"

namespace fs = std::filesystem;
namespace gt = grconv::testing;
using namespace grconv;
using gt::TempDir;

namespace {

fs::path g_root;

void put(const std::string& target, const std::string& name, const void* data, size_t size) {
  const fs::path dir = g_root / target;
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), std::streamsize(size));
}
void put(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
  put(target, name, bytes.data(), bytes.size());
}
void put(const std::string& target, const std::string& name, const std::string& text) {
  put(target, name, text.data(), text.size());
}
std::vector<uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
std::string with_prefix(char prefix, const std::vector<uint8_t>& bytes) {
  return std::string(1, prefix) + std::string(bytes.begin(), bytes.end());
}
std::string with_prefix(char prefix, const std::string& text) { return std::string(1, prefix) + text; }

void npy_seeds() {
  Tensor t(Shape{2, 3});
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = float(i) - 1.5f;
  put("npy", "f32_2x3.npy", serialize_npy(make_npy(t)));
  for (NpyDtype d : {NpyDtype::u8, NpyDtype::i64, NpyDtype::boolean, NpyDtype::f64, NpyDtype::u16}) {
    NpyArray a;
    a.dtype = d;
    a.shape = {2, 2};
    a.bytes.assign(4 * npy_item_size(d), 1);
    put("npy", "dtype_" + std::to_string(int(d)) + ".npy", serialize_npy(a));
  }
  NpyArray scalar;
  scalar.shape = {};
  scalar.bytes.assign(4, 0);
  put("npy", "scalar.npy", serialize_npy(scalar));
  const TempDir tmp;
  write_npz(tmp / "a.npz", {{"depth", t}, {"rgb", Tensor(Shape{1, 2, 2})}});
  put("npz", "two_arrays.npz", slurp(tmp / "a.npz"));
}

void model_seeds() {
  for (int inputs : {1, 4}) {
    const Architecture arch{1, inputs, 4};
    const ModelWeights w = gt::synthetic_weights(arch);
    put("model_file", "float_c1_n" + std::to_string(inputs) + ".grconv",
        serialize_model_file(make_float_model_file(w, {{"note", "seed"}})));
    quant::Calibrator cal(w);
    Tensor frame(Shape{inputs, 16, 16});
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (float& v : frame.data) v = u(rng);
    cal.add_frame(frame);
    const quant::QuantizedModel q = quant::quantize_model(w, cal.ranges({}));
    put("int8_model_file", "int8_c1_n" + std::to_string(inputs) + ".grconv",
        serialize_model_file(quant::make_int8_model_file(q)));
  }
}

void torch_seeds() {
  const ModelWeights w = gt::synthetic_weights({1, 1, 4});
  const TempDir tmp;
  int i = 0;
  for (auto container : {gt::Container::zip, gt::Container::legacy})
    for (auto content : {gt::Content::state_dict, gt::Content::module}) {
      gt::SaveOptions opt;
      opt.container = container;
      opt.content = content;
      const auto bytes = gt::save_checkpoint(w, opt, tmp);
      put("torch_checkpoint", "checkpoint_" + std::to_string(i++) + ".pt", bytes);
      if (container == gt::Container::legacy) put("pickle", "legacy_" + std::to_string(i) + ".pkl", bytes);
    }
  // Hand-written pickles: protocol 2 empty dict; a list of mixed values; a refused global.
  put("pickle", "empty_dict.pkl", std::string("\x80\x02}.", 4));
  put("pickle", "list.pkl",  // [1, 1.0, "a"] with a memo entry
      std::vector<uint8_t>{0x80, 2, ']', 'q', 0,   '(', 'K', 1, 'G', 0x3f, 0xf0, 0,  0,
                           0,    0, 0,   0,   'X', 1,   0,   0, 0,   'a',  'e',  '.'});
  put("pickle", "refused_global.pkl",
      std::string("\x80\x02"
                  "cos\nsystem\n"
                  "X\x02\x00\x00\x00ls\x85R.",
                  23));
}

void dataset_seeds() {
  put("cornell_grasps", "two_rects.txt",
      "253.0 319.0\n309.0 324.0\n307.0 350.0\n251.0 345.0\n"
      "257 305\n301 314\n296 341\n252 332\n");
  put("cornell_grasps", "nan_group.txt", "NaN NaN\n1 2\n3 4\n5 6\n10.5 20.5\n11.5 21.5\n12.5 22.5\n");
  put("cornell_grasps", "odd.txt", "1 2\n3 4\n5\n");
  put("jacquard_grasps", "lines.txt", "512.3;498.1;-45.0;60.2;20.0\n400;400;90;30;15\n");
  put("jacquard_grasps", "bad.txt", "1;2;3\nx;y;z;w;h\n1;2;3;4;5;6\n");
  put("cornell_pcd", "small.txt",
      "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\n"
      "COUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n"
      "100.5 -20.25 650.0 4.2108e+06 0\n101.5 -20.25 651.0 4.2108e+06 65\n102.5 -19.25 652.0 4.2108e+06 3071\n");
}

void calib_seeds() {
  const TempDir tmp;
  calib::IntrinsicsResult in;
  in.camera = {640, 480, 600.0, 601.0, 319.5, 239.5, {0.01, -0.02, 0.001, 0.0, 0.0}};
  in.rms_px = 0.21;
  in.views = 12;
  in.view_rms_px.assign(12, 0.2);
  calib::write_intrinsics(tmp / "intrinsics.json", in);
  put("calib_files", "intrinsics.json", with_prefix('\0', slurp(tmp / "intrinsics.json")));
  calib::HandEyeResult he;
  he.base_T_camera.translation() << 0.7, 0.1, 0.6;
  he.base_T_camera.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d(0.1, 1.0, 0.0).normalized()).toRotationMatrix();
  he.stations = 8;
  calib::write_hand_eye(tmp / "hand_eye.json", he);
  put("calib_files", "hand_eye.json", with_prefix('\1', slurp(tmp / "hand_eye.json")));
  put("calib_files", "rgbd_calibration.json",
      with_prefix('\3',
                  R"({"type": "grconv.rgbd_calibration", "version": 1,)"
                  R"( "colour": {"width_px": 640, "height_px": 480, "fx_px": 615.0, "fy_px": 615.0,)"
                  R"( "cx_px": 320.0, "cy_px": 240.0},)"
                  R"( "depth": {"width_px": 848, "height_px": 480, "fx_px": 425.0, "fy_px": 425.0,)"
                  R"( "cx_px": 424.0, "cy_px": 240.0},)"
                  R"( "depth_to_colour": {"rotation": [0.99999, 0.0044, 0.0, -0.0044, 0.99999, 0.0, 0.0, 0.0, 1.0],)"
                  R"( "translation_m": [0.0148, 0.0002, 0.0003]}})"));
  synth::write_scene_camera(tmp / "camera.json", synth::SceneCamera{});
  put("scene_camera", "camera.json", slurp(tmp / "camera.json"));
  put("pick_place_config", "overrides.json",
      R"({"limb": "left", "rate_hz": 50, "hover_m": 0.1, "home_rad": [0, -0.55, 0, 0.75, 0, 1.26, 0],)"
      R"( "workspace_min_m": [0.3, -0.2, -0.3], "workspace_max_m": [1.0, 0.7, 0.3], "cycles": 2,)"
      R"( "grasp_timeout_s": 0.5, "ik_random_seeds": 4, "comment": "seed"})");
  put("pick_place_config", "empty.json", "{}");
  put("pick_place_config", "typo.json", R"({"hover": 0.1})");
}

void can_seeds(const std::string& source_dir) {
  namespace co = can::canopen;
  put("can_bus_config", "baxter_left.yaml", slurp(source_dir + "/drivers/can/config/baxter_left.yaml"));
  put("can_bus_config", "baxter_right.yaml", slurp(source_dir + "/drivers/can/config/baxter_right.yaml"));
  const std::vector<co::Message> messages = {
      co::NmtMessage{co::NmtCommand::start, 0},
      co::SyncMessage{0},
      co::SyncMessage{7},
      co::EmcyMessage{3, 0x8140, 0x11, {}},
      co::RpdoMessage{2, 0x000F, 123456},
      co::TpdoMessage{2, 0x0637, -98765},
      co::HeartbeatMessage{5, co::NmtState::operational},
      co::SdoRequest{1, co::SdoKind::download, 0x6060, 0, 1, 1},
      co::SdoRequest{1, co::SdoKind::upload, 0x6041, 0, 0, 0},
      co::SdoResponse{1, co::SdoKind::upload, 0x6041, 0, 0x0237, 2},
      co::SdoAbort{1, true, 0x607A, 0, 0x06090030},
  };
  std::vector<uint8_t> all;
  int i = 0;
  for (const co::Message& m : messages) {
    const ::can_frame f = co::encode(m);
    put("can_frames", "frame_" + std::to_string(i++) + ".bin", &f, sizeof f);
    all.insert(all.end(), reinterpret_cast<const uint8_t*>(&f), reinterpret_cast<const uint8_t*>(&f) + sizeof f);
  }
  put("can_frames", "all.bin", all);
  ::can_frame err{};
  err.can_id = CAN_ERR_FLAG | 0x40 | 0x04;  // bus-off + controller problem
  err.len = 8;
  put("can_frames", "error_frame.bin", &err, sizeof err);
}

void dds_seeds() {
  // FuzzedDataProvider input: the bytes steer choices (sample kind, lengths, NaNs); a few varied patterns.
  std::mt19937 rng(11);
  for (int i = 0; i < 6; ++i) {
    std::vector<uint8_t> b(64 + 96 * i);
    for (auto& x : b) x = uint8_t(rng());
    put("dds_samples", "random_" + std::to_string(i) + ".bin", b);
  }
  put("dds_samples", "zeros.bin", std::vector<uint8_t>(256, 0));
  put("dds_samples", "ones.bin", std::vector<uint8_t>(256, 0xff));
}

// fuzz_dds_wire input: a type byte (its switch order), then the payload Cyclone serialised for our writer.
template <class Msg>
void wire_seed(fuzz::WireTypes& types, uint8_t type, const std::string& name, const Msg& m) {
  std::vector<uint8_t> b = types.get<Msg>().serialize(m);
  b.insert(b.begin(), type);
  put("dds_wire", name + ".bin", b);
}

void dds_wire_seeds() {
  fuzz::WireTypes types;
  msg::GraspArray a;
  a.header = {{1700000000, 5}, "camera_color_optical_frame"};
  a.frame_number = 7;
  a.camera_id = "camera0";
  a.source_frame = "pcd0190";
  a.image_width = 640;
  a.image_height = 480;
  a.roi_x = 208;
  a.roi_y = 128;
  a.roi_width = a.roi_height = 224;
  a.latency = {1, 2, 9, 0.5f, 0.1f, 13};
  a.grasps = {{320, 240, 0.3f, 60, 30, 0.9f, 0.01f, -0.02f, 0.7f, 0.08f, true},
              {100, 50, -1.2f, 40, 20, 0.4f, NAN, NAN, NAN, NAN, false}};
  wire_seed(types, 0, "grasps_two", a);
  a.grasps.assign(msg::kMaxGrasps, a.grasps[0]);
  a.camera_id.assign(grconv_msgs_msg_GraspArray_Constants_MAX_CAMERA_ID, 'c');
  wire_seed(types, 0, "grasps_at_bounds", a);
  a.grasps.assign(1, {NAN, 1, 9, 1, 1, NAN, 0, 0, -1, 0, true});  // what valid() refuses
  wire_seed(types, 0, "grasps_nan", a);

  msg::EdgeStatus st;
  st.camera_id = "camera0";
  st.source = "replay:/data/cornell";
  st.state = "running";
  st.model_hash = "0123abcd";
  st.model = "int8 avx512vnni x2";
  st.isa = "avx512vnni";
  st.threads = 2;
  st.camera_rate_hz = st.publish_rate_hz = 10;
  st.uptime_s = 12.5;
  wire_seed(types, 1, "status", st);

  msg::JointCommand jc;
  jc.names = kin::baxter_arm(kin::Limb::left).joint_names();
  jc.command.assign(jc.names.size(), 0.25);
  wire_seed(types, 2, "joint_command", jc);
  jc.command[3] = NAN;
  wire_seed(types, 2, "joint_command_nan", jc);

  msg::JointState js;
  js.header.stamp = {1700000000, 6};
  for (kin::Limb l : {kin::Limb::left, kin::Limb::right})
    for (const std::string& n : kin::baxter_arm(l).joint_names()) js.name.push_back(n);
  js.name.push_back("head_pan");
  js.position.assign(js.name.size(), 0.1);
  js.velocity.assign(js.name.size(), 0.0);
  wire_seed(types, 3, "joint_state", js);

  msg::GripperCommand gc;
  gc.gripper = "left_gripper";
  gc.position = 40;
  gc.command_id = 3;
  wire_seed(types, 4, "gripper_command", gc);

  msg::GripperState gs;
  gs.gripper = "left_gripper";
  gs.enabled = gs.calibrated = gs.ready = true;
  gs.position = 100;
  wire_seed(types, 5, "gripper_state", gs);
  gs.position = NAN;
  wire_seed(types, 5, "gripper_state_nan", gs);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus folder>\n", argv[0]);
    return 2;
  }
  g_root = argv[1];
  try {
    npy_seeds();
    model_seeds();
    torch_seeds();
    dataset_seeds();
    calib_seeds();
    can_seeds(GRCONV_SOURCE_DIR);
    dds_seeds();
    dds_wire_seeds();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_fuzz_corpus: %s\n", e.what());
    return 1;
  }
  return 0;
}
