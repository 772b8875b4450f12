#pragma once
// Weights from a NumPy .npz of state_dict entries ("<key>.npy" members), such as ../shared's weights.npz.
#include "model/runtime/graph/architecture.hpp"

namespace grconv {

ModelWeights read_weights_npz(const std::string& path);

}  // namespace grconv
