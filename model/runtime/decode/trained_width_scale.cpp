#include "model/runtime/decode/trained_width_scale.hpp"

#include <cmath>

#include "model/base/error.hpp"
#include "model/runtime/format/model_file.hpp"

namespace grconv {
namespace {

// A positive finite number at metadata[a][b]...; 0 when absent or not one.
float number_at(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  const nlohmann::json* node = &j;
  for (const char* k : keys) {
    if (!node->is_object() || !node->contains(k)) return 0;
    node = &(*node)[k];
  }
  if (!node->is_number()) return 0;
  const double v = node->get<double>();
  return std::isfinite(v) && v > 0 ? float(v) : 0;
}

}  // namespace

float trained_width_scale(const nlohmann::json& metadata) {
  if (const float n = number_at(metadata, {"decode", "width_scale"}); n > 0) return n;
  return number_at(metadata, {"training", "options", "width_norm"});
}

DecodeOptions decode_options_for_model(DecodeOptions options, const std::string& model_path) {
  if (options.mode != DecodeMode::corrected || options.width_scale > 0) return options;
  options.width_scale = trained_width_scale(read_model_file(model_path).metadata);
  return options;
}

}  // namespace grconv
