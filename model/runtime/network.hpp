#pragma once
// One interface over every executor (float reference, int8 scalar oracle, int8 SIMD) so programs pick
// the model file and the ISA, not the code path.
#include <memory>
#include <string>

#include "model/runtime/graph/float_model.hpp"

namespace grconv::kernels {
class ThreadPool;
}

namespace grconv {

struct NetworkOptions {
  std::string isa = "auto";  // int8 only: auto | scalar | avx2 | avxvnni | avx512vnni | neon ...
  int threads = 1;
};

class Network {
 public:
  virtual ~Network() = default;
  virtual const Architecture& arch() const = 0;
  virtual std::string description() const = 0;  // e.g. "float32 reference", "int8 avx512vnni x2"
  // input [n, H, W] (or [1, n, H, W]); the outputs are written into `out` (reused between frames).
  virtual void run(const Tensor& input, NetworkOutputs& out) = 0;
  // The network's worker threads, for the stages around it (preprocess, decode) to share: nullptr when the
  // executor has none (float reference). Never used while run() is in progress.
  virtual kernels::ThreadPool* thread_pool() { return nullptr; }
};

// Opens a model file and builds the matching executor (float32 or int8 by the file's kind).
std::unique_ptr<Network> load_network(const std::string& model_path, const NetworkOptions& options = {});

class FloatNetwork final : public Network {
 public:
  explicit FloatNetwork(const ModelWeights& weights) : model_(weights) {}
  const Architecture& arch() const override { return model_.arch(); }
  std::string description() const override { return "float32 reference"; }
  void run(const Tensor& input, NetworkOutputs& out) override { out = model_.forward(input); }

 private:
  FloatModel model_;
};

}  // namespace grconv
