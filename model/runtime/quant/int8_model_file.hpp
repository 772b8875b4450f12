#pragma once
// QuantizedModel ↔ model file (kind int8; docs/model-format.md, "int8 models"). Tensors per layer L:
//   L.weight_q i8 [out, k, k, in] (OHWI), L.bias_q i32 [out], L.weight_scale f32 [out],
//   L.multiplier i32 [out], L.shift i32 [out] (not for heads), heads.output_scale f32 [heads];
//   per activation T (input, conv1, ..., res<r>.mid, res<r>, conv4, conv5): activation.T.scale f64 [channels].
// Metadata (JSON): {"int8": {"version": 1, "tensors": {T: {"zero_point": z}},
//   "residual": {L: {"multiplier": m, "shift": e}}, "calibration": {...provenance...}}}.
#include <string>

#include "model/runtime/format/model_file.hpp"
#include "model/runtime/quant/quantized_model.hpp"

namespace grconv::quant {

inline constexpr int kInt8FormatVersion = 1;

ModelFile make_int8_model_file(const QuantizedModel& model);

// Missing, extra, mis-typed or mis-shaped tensors, bad metadata, or numbers that are inconsistent with each
// other (validate_quantized_model) → grconv::Error naming the problem.
QuantizedModel int8_model_from_file(const ModelFile& file);

QuantizedModel load_int8_model(const std::string& path);
void save_int8_model(const std::string& path, const QuantizedModel& model);

}  // namespace grconv::quant
