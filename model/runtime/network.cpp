#include "model/runtime/network.hpp"

#include "model/base/error.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/quant/int8_model_file.hpp"
#include "model/runtime/quant/int8_network.hpp"

namespace grconv {

std::unique_ptr<Network> load_network(const std::string& model_path, const NetworkOptions& options) {
  ModelFile file = read_model_file(model_path);
  try {
    if (file.kind == ModelKind::float32) return std::make_unique<FloatNetwork>(float_weights_from_model_file(file));
    return std::make_unique<quant::Int8Network>(quant::int8_model_from_file(file), options);
  } catch (const Error& e) {
    throw Error(model_path + ": " + e.what());
  }
}

}  // namespace grconv
