#include "model/tools/io/reference_weights.hpp"

#include "model/runtime/io/npy.hpp"

namespace grconv {

ModelWeights read_weights_npz(const std::string& path) {
  ModelWeights w;
  for (auto& [name, array] : read_npz(path))
    if (!name.ends_with("num_batches_tracked")) w.tensors[name] = array.to_float();
  w.arch = infer_architecture(w.tensors);
  validate_weights(w);
  return w;
}

}  // namespace grconv
