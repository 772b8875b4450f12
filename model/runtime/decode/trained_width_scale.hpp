#pragma once
// The scale a model's width map was trained at. The network predicts width / N for a training target of
// clip(length, 0, N) / N px; decoding must multiply by the same N to read lengths back. The reference trains
// N = S/2 = 112 and decodes × 150 (its defect: every rectangle 1.34× too long); `grconv train --width-norm N`
// may pick another N. So a model file says its N, and the corrected decoding uses it.
#include <string>

#include <nlohmann/json.hpp>

#include "model/runtime/decode/grasp_decoder.hpp"

namespace grconv {

// N from a model file's metadata: decode.width_scale (written by grconv train, carried over by grconv
// quantize), else training.options.width_norm (float files written before decode.width_scale), else 0: the
// file does not say (an imported reference checkpoint, trained at S/2).
float trained_width_scale(const nlohmann::json& metadata);

// `options` for the maps of the model in `model_path`: in corrected mode with no explicit width_scale, the
// model's trained N when its file records one (parity keeps the reference's 150 by definition). Throws
// grconv::Error when the file cannot be read.
DecodeOptions decode_options_for_model(DecodeOptions options, const std::string& model_path);

}  // namespace grconv
