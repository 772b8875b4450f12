#include "model/runtime/network.hpp"

#include "model/core/error.hpp"
#include "model/format/model_file.hpp"

namespace grconv {

std::unique_ptr<Network> load_network(const std::string& model_path, const NetworkOptions& options) {
  (void)options;
  ModelFile file = read_model_file(model_path);
  if (file.kind == ModelKind::float32) {
    try {
      return std::make_unique<FloatNetwork>(float_weights_from_model_file(file));
    } catch (const Error& e) {
      throw Error(model_path + ": " + e.what());
    }
  }
  throw Error(model_path + ": int8 models are not supported by this build yet");
}

}  // namespace grconv
