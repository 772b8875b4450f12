// A model file says the scale its width map was trained at, grconv quantize's int8 file keeps it, and the
// corrected decoding reads widths back at it (parity stays the reference's × 150).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/shared_data.hpp"
#include "int8_test_util.hpp"
#include "model/base/error.hpp"
#include "model/runtime/decode/trained_width_scale.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/quant/int8_model_file.hpp"
#include "model/tools/quant/calibration.hpp"
#include "model/tools/quant/quantizer.hpp"

namespace grconv {
namespace {

namespace tu = grconv::testing;

TEST(TrainedWidthScale, ReadsTheDecodeBlockThenTheTrainingOptions) {
  EXPECT_EQ(trained_width_scale(nlohmann::json::object()), 0.f) << "an imported checkpoint says nothing";
  EXPECT_EQ(trained_width_scale({{"decode", {{"width_scale", 150}}}}), 150.f);
  EXPECT_EQ(trained_width_scale({{"training", {{"options", {{"width_norm", 128.0}}}}}}), 128.f) << "older float files";
  EXPECT_EQ(trained_width_scale(
                {{"decode", {{"width_scale", 140}}}, {"training", {{"options", {{"width_norm", 128}}}}}}),
            140.f)
      << "the decode block wins";
  for (const nlohmann::json& bad : {nlohmann::json(-5), nlohmann::json(0), nlohmann::json("150"), nlohmann::json()})
    EXPECT_EQ(trained_width_scale({{"decode", {{"width_scale", bad}}}}), 0.f) << bad.dump();
}

TEST(TrainedWidthScale, CorrectedDecodingUsesTheModelsScaleAndInt8KeepsIt) {
  tu::TempDir dir;
  const Architecture arch{4, 4, 4};
  const ModelWeights weights = tu::random_weights(arch, 3);
  const std::string float_path = dir / "float.grcv", int8_path = dir / "int8.grcv", bare = dir / "bare.grcv";
  write_model_file(float_path, make_float_model_file(weights, {{"decode", {{"width_scale", 150.0}}}}));
  write_model_file(bare, make_float_model_file(weights));

  DecodeOptions corrected;
  corrected.mode = DecodeMode::corrected;
  EXPECT_EQ(decode_options_for_model(corrected, float_path).width_scale, 150.f);
  EXPECT_EQ(decode_options_for_model(corrected, bare).width_scale, 0.f) << "unrecorded: the decoder's S/2";
  DecodeOptions parity;
  EXPECT_EQ(decode_options_for_model(parity, float_path).width_scale, 0.f) << "parity is the reference's × 150";
  DecodeOptions explicit_scale = corrected;
  explicit_scale.width_scale = 99;
  EXPECT_EQ(decode_options_for_model(explicit_scale, float_path).width_scale, 99.f) << "an explicit scale wins";
  EXPECT_THROW(decode_options_for_model(corrected, dir / "missing.grcv"), Error);

  // The int8 file carries the float model's decode block (as grconv quantize writes it).
  quant::Calibrator calibrator(weights);
  calibrator.add_frame(tu::random_input(4, 32, 32, 5));
  quant::QuantizedModel q = quant::quantize_model(weights, calibrator.ranges({}), {}, {});
  q.decode = {{"width_scale", trained_width_scale(read_model_file(float_path).metadata)}};
  quant::save_int8_model(int8_path, q);
  EXPECT_EQ(quant::load_int8_model(int8_path).decode, q.decode);
  EXPECT_EQ(decode_options_for_model(corrected, int8_path).width_scale, 150.f);

  // And the decoder reads lengths back at that scale: a flat width map of 0.5 → 75 px, not 56.
  NetworkOutputs maps;
  for (Tensor* t : {&maps.pos, &maps.cos, &maps.sin, &maps.width}) *t = Tensor({32, 32});
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const size_t i = size_t(y * 32 + x);
      maps.pos.data[i] = std::exp(-float((y - 16) * (y - 16) + (x - 16) * (x - 16)) / 50.f);  // one bump
      maps.cos.data[i] = 1.f;
      maps.width.data[i] = 0.5f;
    }
  DecodeOptions o = decode_options_for_model(corrected, int8_path);
  o.min_distance = 4;
  GraspDecoder decoder(o, 32, 32);
  std::vector<Grasp> grasps;
  decoder.decode(maps, grasps);
  ASSERT_EQ(grasps.size(), 1u);
  EXPECT_NEAR(grasps[0].length, 75.f, 1e-3f);
}

}  // namespace
}  // namespace grconv
