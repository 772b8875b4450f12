// grconv infer: one frame through the network; writes the four raw maps, the decoded grasps and an overlay.
//   --input X.npy              a ready network input [n,H,W] (or .npz with 'x')
//   --rgb R.png --depth D.tiff a camera frame: cropped and normalised as the reference does (docs/pipeline.md):
//       --center X,Y given            → the 224 window centred there (clamped into the frame);
//       a Cornell cpos file beside R   → the dataset's crop, centred on the ground truth (pcdNNNNr.png →
//                                        pcdNNNNcpos.txt), so results compare with `grconv eval`;
//       a square frame larger than 224 → the whole frame resized (Jacquard);
//       otherwise                      → the centre window (the reference CameraData crop).
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "grconv/command.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/grasp_files.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/decode/trained_width_scale.hpp"
#include "model/runtime/decode/grasp_json.hpp"
#include "model/runtime/decode/grasp_overlay.hpp"
#include "model/runtime/io/npy.hpp"
#include "model/runtime/preprocess/preprocess.hpp"
#include "model/runtime/network.hpp"
#include "model/base/paths.hpp"

namespace grconv::cli {
namespace {

namespace fs = std::filesystem;

struct InferArgs {
  std::string model, input, rgb, depth, center, out, isa = "auto", decode = "parity", depth_norm = "training";
  int threads = 1;
  int grasps = 1;
  bool no_inpaint = false;
};

Tensor load_input(const std::string& path) {
  if (path.ends_with(".npz")) {
    auto arrays = read_npz(path);
    auto it = arrays.find("x");
    if (it == arrays.end()) throw Error(path + ": .npz has no member 'x'");
    return it->second.to_float();
  }
  NpyArray a = read_npy(path);
  if (a.dtype != NpyDtype::f32) throw Error(path + ": input must be float32");
  return a.to_float();
}

cv::Mat load_depth(const std::string& path) {
  if (path.ends_with(".txt")) return read_cornell_pcd_depth(path);  // Cornell point cloud
  if (path.ends_with(".npy")) {
    Tensor t = read_npy(path).to_float();
    if (t.shape.size() == 3 && t.shape[2] == 1) t.shape.pop_back();
    if (t.shape.size() != 2) throw Error(path + ": depth .npy must be [H, W] (metres)");
    cv::Mat m(int(t.shape[0]), int(t.shape[1]), CV_32FC1);
    std::copy(t.data.begin(), t.data.end(), m.ptr<float>(0));
    return m;
  }
  return read_depth_tiff(path);
}

// "X,Y" (column, row) in frame pixels.
std::pair<int, int> parse_center(const std::string& text) {
  const auto comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    size_t used = 0;
    const int x = std::stoi(text.substr(0, comma), &used);
    const int y = std::stoi(text.substr(comma + 1));
    return {x, y};
  } catch (const std::exception&) {
    throw Error("--center '" + text + "': expected X,Y in pixels");
  }
}

struct CropChoice {
  CropWindow crop;
  std::string reason;
};

CropChoice choose_crop(const InferArgs& args, const cv::Mat& rgb, int size) {
  const int h = rgb.rows, w = rgb.cols;
  if (!args.center.empty()) {
    const auto [x, y] = parse_center(args.center);
    return {crop_around(y, x, h, w, size), "--center"};
  }
  const std::string r = args.rgb;
  if (r.ends_with("r.png")) {
    const std::string cpos = r.substr(0, r.size() - 5) + "cpos.txt";
    if (fs::exists(cpos)) {
      const auto gt = read_cornell_grasps(cpos);
      if (!gt.rects.empty()) {
        const PixelIndex c = rectangles_center(gt.rects);
        return {crop_around(int(c.row), int(c.col), h, w, size), "ground truth centre (" + cpos + ")"};
      }
    }
  }
  if (h == w && h > size) return {full_frame(h, w), "whole square frame resized"};
  return {centre_crop(h, w, size), "centre of the frame"};
}

void run_infer(const InferArgs& args) {
  const bool frame_mode = !args.rgb.empty() || !args.depth.empty();
  if (frame_mode == !args.input.empty()) throw Error("give either --input, or --rgb and --depth");
  const std::string model_path = args.model.empty() ? default_model_path() : args.model;
  auto network = load_network(model_path, {args.isa, args.threads});
  const Architecture& arch = network->arch();
  nlohmann::json report = {{"model", model_path}, {"network", network->description()}};

  Tensor input;
  cv::Mat view;  // what the network saw, for the overlay
  int size = 224;
  if (frame_mode) {
    const InputMode mode = input_mode_for_channels(arch.input_channels);
    RgbdFrame frame;
    if (mode != InputMode::depth) {
      if (args.rgb.empty()) throw Error("this model needs --rgb");
      frame.rgb = read_rgb_image(args.rgb);
    }
    if (mode != InputMode::rgb) {
      if (args.depth.empty()) throw Error("this model needs --depth");
      frame.depth = load_depth(args.depth);
    }
    if (!frame.rgb.empty() && !frame.depth.empty() && frame.rgb.size() != frame.depth.size())
      throw Error("--rgb and --depth differ in size");
    const cv::Mat& any = frame.rgb.empty() ? frame.depth : frame.rgb;
    PreprocessOptions popt;
    popt.mode = mode;
    if (args.depth_norm == "camera_quirk") popt.depth_normalisation = DepthNormalisation::camera_quirk;
    else if (args.depth_norm != "training")
      throw Error("--depth-norm '" + args.depth_norm + "': expected training or camera_quirk");
    popt.inpaint = !args.no_inpaint;
    const CropChoice choice = choose_crop(args, any, size);
    Preprocessor(popt).run(frame, choice.crop, input);
    report["crop"] = {
        {"top", choice.crop.top}, {"left", choice.crop.left}, {"size", choice.crop.size}, {"why", choice.reason}};
    report["frame"] = {{"width", any.cols}, {"height", any.rows}};
    report["depth_normalisation"] = args.depth_norm;
    if (!frame.rgb.empty())
      view = frame.rgb(cv::Rect(choice.crop.left, choice.crop.top, choice.crop.size, choice.crop.size));
  } else {
    input = load_input(args.input);
  }
  NetworkOutputs out;
  network->run(input, out);
  const int h = int(out.pos.shape.at(0)), w = int(out.pos.shape.at(1));
  DecodeOptions dopt;
  dopt.mode = parse_decode_mode(args.decode);
  dopt.max_grasps = args.grasps;
  dopt = decode_options_for_model(dopt, model_path);
  GraspDecoder decoder(dopt, h, w);
  std::vector<Grasp> grasps;
  decoder.decode(out, grasps);

  fs::create_directories(args.out);
  write_npy(args.out + "/pos.npy", out.pos);
  write_npy(args.out + "/cos.npy", out.cos);
  write_npy(args.out + "/sin.npy", out.sin);
  write_npy(args.out + "/width.npy", out.width);
  write_npy(args.out + "/q.npy", decoder.quality_map());
  write_npy(args.out + "/angle.npy", decoder.angle_map());
  write_npy(args.out + "/width_px.npy", decoder.width_map());
  report["decode"] = to_string(dopt.mode);
  report["input_size"] = {h, w};
  report["grasps"] = grasps_to_json(grasps);
  if (report.contains("crop")) {
    // Frame pixel of each centre (only meaningful when the window was not resized).
    const auto& c = report["crop"];
    const double scale = double(c["size"].get<int>()) / double(h);
    for (auto& g : report["grasps"]) {
      g["frame_col"] = c["left"].get<int>() + (g["col"].get<int>() + 0.5) * scale - 0.5;
      g["frame_row"] = c["top"].get<int>() + (g["row"].get<int>() + 0.5) * scale - 0.5;
    }
  }
  std::ofstream(args.out + "/grasps.json") << report.dump(1) << "\n";
  if (!view.empty()) {
    const cv::Mat overlay = draw_grasp_overlay(view, decoder.quality_map(), grasps);
    if (!cv::imwrite(args.out + "/overlay.png", overlay)) throw Error(args.out + "/overlay.png: cannot write");
  }
  std::fprintf(stderr, "grconv infer: %zu grasp(s)%s -> %s/grasps.json\n", grasps.size(),
               grasps.empty() ? "" : (", best quality " + std::to_string(grasps[0].quality)).c_str(), args.out.c_str());
}

void add_infer(CLI::App& root) {
  auto args = std::make_shared<InferArgs>();
  auto* cmd = root.add_subcommand("infer", "Run the network on one frame; write the maps, grasps.json and overlay.png");
  cmd->add_option("--model", args->model, "Model file (default: the bundled default model)");
  cmd->add_option("--input", args->input, "Network input .npy [n,H,W] / [1,n,H,W], or .npz with 'x'");
  cmd->add_option("--rgb", args->rgb, "Colour image (PNG), for a camera frame");
  cmd->add_option("--depth", args->depth, "Depth: float32 tiff or .npy in metres, or a Cornell pcdNNNN.txt");
  cmd->add_option("--center", args->center, "Crop centre X,Y (frame pixels) for --rgb/--depth");
  cmd->add_option("--depth-norm", args->depth_norm,
                  "training (clip(d - mean, -1, 1), default) or camera_quirk (the reference camera path's d/255)");
  cmd->add_flag("--no-inpaint", args->no_inpaint, "Do not inpaint missing depth (0 or NaN) in the crop");
  cmd->add_option("--decode", args->decode, "parity (the reference post-processing, default) or corrected");
  cmd->add_option("--grasps", args->grasps, "Number of grasps to report (best first)")->check(CLI::Range(1, 100));
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_option("--isa", args->isa, "Kernel ISA for int8 models (auto, scalar, avx2, avxvnni, avx512vnni)");
  cmd->add_option("--threads", args->threads, "Worker threads")->check(CLI::Range(1, 64));
  cmd->callback([args] { run_infer(*args); });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_infer);
}  // namespace grconv::cli
