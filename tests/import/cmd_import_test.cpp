// End to end through the programs: `grconv import` then `grconv infer`, and the one-line errors both give
// for bad checkpoints, bad models and bad .npy inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/shared_data.hpp"
#include "import/torch_writer.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/io/npy.hpp"

namespace grconv {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::TempDir;

struct RunResult {
  int exit_code = -1;
  std::string err;  // stderr
};

// Runs `grconv ARGS` from the build tree, capturing stderr.
RunResult grconv_cli(const std::string& args, const TempDir& tmp) {
  const std::string exe = GRCONV_BIN_DIR "/grconv";
  if (!std::filesystem::exists(exe)) {
    ADD_FAILURE() << exe << " is missing: build the grconv target before test_import";
    return {};
  }
  const std::string err_path = tmp / "stderr.txt";
  const int status = std::system((exe + " " + args + " >/dev/null 2>" + err_path).c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream in(err_path);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

void expect_one_line_failure(const RunResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, StartsWith("grconv: error: "));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(needle));
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

TEST(Cli, ImportThenInferReproducesTheGoldenOutputs) {
  GRCONV_REQUIRE_SHARED("models/grconvnet3_cornell_rgbd_ch16/epoch_30_iou_0.97");
  TempDir tmp;
  const std::string dir = ::grconv::testing::reference_model_dir();
  const std::string model = tmp / "ch16.grcv";
  const RunResult imported = grconv_cli("import --from " + dir + "/epoch_30_iou_0.97 --out " + model, tmp);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_THAT(imported.err, HasSubstr("C=16 n=4"));
  const RunResult inferred =
      grconv_cli("infer --model " + model + " --input " + dir + "/golden_0.npz --out " + (tmp / "out"), tmp);
  ASSERT_EQ(inferred.exit_code, 0) << inferred.err;
  const auto golden = read_npz(dir + "/golden_0.npz");
  for (const char* name : {"pos", "cos", "sin", "width"}) {
    const Tensor got = read_npy_float(tmp / "out" + "/" + name + ".npy");
    const Tensor want = golden.at(name).to_float();
    EXPECT_EQ(got.shape, (Shape{224, 224})) << name;
    ASSERT_EQ(got.data.size(), want.data.size()) << name;
    float max_abs = 0;
    for (size_t i = 0; i < got.data.size(); ++i) max_abs = std::max(max_abs, std::abs(got.data[i] - want.data[i]));
    EXPECT_LE(max_abs, 1e-4f) << name;
    RecordProperty(std::string(name) + "_max_abs", std::to_string(max_abs));
  }
}

TEST(Cli, ImportsAZipStateDict) {
  TempDir tmp;
  const ModelWeights w = testing::synthetic_weights({8, 3, 4}, 11);
  write_bytes(tmp / "sd.pt", testing::save_checkpoint(w, {}, tmp));
  const RunResult r = grconv_cli("import --from " + (tmp / "sd.pt") + " --out " + (tmp / "m.grcv"), tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("pytorch-zip, state_dict"));
  const ModelWeights back = load_float_weights(tmp / "m.grcv");
  EXPECT_EQ(back.arch, w.arch);
  for (const auto& [key, t] : w.tensors) EXPECT_EQ(back.at(key).data, t.data) << key;
  const ModelFile file = read_model_file(tmp / "m.grcv");
  EXPECT_EQ(file.metadata["import"]["source_file"], "sd.pt");
}

TEST(Cli, ImportFailuresAreOneLine) {
  TempDir tmp;
  testing::PickleWriter p;
  p.proto(2).global("os", "system").str("touch " + (tmp / "pwned")).op(0x85).reduce().stop();
  write_bytes(tmp / "evil.pt", testing::TorchSaver::zip_bytes({{"archive/data.pkl", p.bytes}}, tmp));
  expect_one_line_failure(grconv_cli("import --from " + (tmp / "evil.pt") + " --out " + (tmp / "m.grcv"), tmp),
                          "refused pickle global 'os.system'");
  EXPECT_FALSE(std::filesystem::exists(tmp / "pwned"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "m.grcv"));

  ModelWeights w = testing::synthetic_weights({4, 4, 4});
  w.tensors.erase("conv6.bias");
  testing::SaveOptions legacy;
  legacy.container = testing::Container::legacy;
  write_bytes(tmp / "partial.pt", testing::save_checkpoint(w, legacy, tmp));
  expect_one_line_failure(grconv_cli("import --from " + (tmp / "partial.pt") + " --out " + (tmp / "m.grcv"), tmp),
                          "missing tensors: conv6.bias");
  expect_one_line_failure(grconv_cli("import --from " + (tmp / "absent.pt") + " --out " + (tmp / "m.grcv"), tmp),
                          "cannot open checkpoint");
}

class CliInfer : public ::testing::Test {
 protected:
  void SetUp() override { write_model_file(model, make_float_model_file(testing::synthetic_weights({4, 4, 4}))); }
  RunResult infer(const std::string& input, const std::string& model_path) {
    return grconv_cli("infer --model " + model_path + " --input " + input + " --out " + (tmp / "out"), tmp);
  }
  TempDir tmp;
  std::string model = tmp / "c4.grcv";
};

TEST_F(CliInfer, RejectsWrongShape) {
  write_npy(tmp / "x.npy", Tensor({3, 224, 224}));
  expect_one_line_failure(infer(tmp / "x.npy", model), "3 channels, the model takes 4");
  write_npy(tmp / "odd.npy", Tensor({4, 223, 224}));
  expect_one_line_failure(infer(tmp / "odd.npy", model), "223x224");
}

TEST_F(CliInfer, RejectsWrongDtype) {
  NpyArray a;
  a.dtype = NpyDtype::f64;
  a.shape = {4, 224, 224};
  a.bytes.resize(size_t(shape_numel(a.shape)) * 8);
  write_npy(tmp / "x.npy", a);
  expect_one_line_failure(infer(tmp / "x.npy", model), "must be float32");
}

TEST_F(CliInfer, RejectsTruncatedNpy) {
  auto bytes = serialize_npy(make_npy(Tensor({4, 224, 224})));
  bytes.resize(bytes.size() - 100);
  write_bytes(tmp / "x.npy", bytes);
  expect_one_line_failure(infer(tmp / "x.npy", model), "truncated .npy data");
  write_bytes(tmp / "y.npy", {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, 0x40, 0});
  expect_one_line_failure(infer(tmp / "y.npy", model), "truncated .npy header");
}

TEST_F(CliInfer, RejectsBadModels) {
  write_npy(tmp / "x.npy", Tensor({4, 224, 224}));
  write_bytes(tmp / "garbage.grcv", {'n', 'o', 'p', 'e', 0, 1, 2, 3, 4, 5, 6, 7});
  expect_one_line_failure(infer(tmp / "x.npy", tmp / "garbage.grcv"), "bad magic");
  auto bytes = serialize_model_file(make_float_model_file(testing::synthetic_weights({4, 4, 4})));
  bytes[bytes.size() / 2] ^= 0x10;
  write_bytes(tmp / "corrupt.grcv", bytes);
  expect_one_line_failure(infer(tmp / "x.npy", tmp / "corrupt.grcv"), "CRC-32 mismatch");
  bytes.resize(bytes.size() / 3);
  write_bytes(tmp / "short.grcv", bytes);
  expect_one_line_failure(infer(tmp / "x.npy", tmp / "short.grcv"), "truncated");
  expect_one_line_failure(infer(tmp / "x.npy", tmp / "absent.grcv"), "cannot open model file");
}

TEST_F(CliInfer, AcceptsAGoodInput) {  // the control for the rejections above
  write_npy(tmp / "x.npy", Tensor({4, 32, 32}, 0.25f));
  const RunResult r = infer(tmp / "x.npy", model);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_npy_float(tmp / "out/pos.npy").shape, (Shape{32, 32}));
}

}  // namespace
}  // namespace grconv
