#pragma once
// Runs a QuantizedModel through the int8 kernel table. Everything is planned when the executor is built (and
// again only if a frame of another size arrives): packed weights per layer, one arena holding every
// activation (lifetimes from the graph, kernels/int8 halos and guard bytes included), per-thread scratch, a
// persistent thread pool. A frame then allocates nothing: quantize the input, run each layer split by output
// rows over the pool, dequantize the heads into the caller's NetworkOutputs (reused when already sized).
#include <memory>
#include <string>
#include <vector>

#include "kernels/int8/dispatch.hpp"
#include "kernels/threading/thread_pool.hpp"
#include "model/runtime/graph/float_model.hpp"
#include "model/runtime/quant/quantized_model.hpp"

namespace grconv::quant {

struct ExecutorOptions {
  int threads = 1;
  int height = 224, width = 224;    // planned frame size (a different size re-plans on first use)
  bool keep_intermediates = false;  // give every activation its own memory (for activation())
};

class Int8Executor {
 public:
  // Validates the model (validate_quantized_model) and plans for options.height × options.width.
  Int8Executor(QuantizedModel model, const kernels::int8::Int8Kernels& kernels, ExecutorOptions options = {});
  ~Int8Executor();
  Int8Executor(const Int8Executor&) = delete;
  Int8Executor& operator=(const Int8Executor&) = delete;

  const QuantizedModel& model() const { return model_; }
  const kernels::int8::Int8Kernels& kernels() const { return kernels_; }
  int threads() const { return options_.threads; }
  kernels::ThreadPool& thread_pool() { return *pool_; }  // shared with the stages around the network
  size_t arena_bytes() const { return arena_bytes_; }
  std::string description() const;  // "int8 avx512vnni x2 (conv_u8s8__avx512vnni, ...)"

  // input: float [n, H, W] or [1, n, H, W] (H, W multiples of 4); throws grconv::Error on a bad input.
  void run(const Tensor& input, NetworkOutputs& out);

  // After run() with keep_intermediates (or for the last tensors otherwise): an activation dequantized to
  // float [C, H, W] (allocates; tests and reports only).
  Tensor activation(const std::string& tensor) const;
  // The raw quantized bytes of an activation's interior, HWC with channel_stride padding (tests).
  std::vector<uint8_t> activation_bytes(const std::string& tensor) const;

 private:
  struct Buffer;
  struct Step;
  void plan(int height, int width);
  void fill_border(int tensor);
  void parallel_rows(int rows, const Step& step, NetworkOutputs* out);

  QuantizedModel model_;
  const kernels::int8::Int8Kernels& kernels_;
  ExecutorOptions options_;
  std::unique_ptr<kernels::ThreadPool> pool_;

  int planned_h_ = 0, planned_w_ = 0;
  std::vector<std::string> tensor_names_;
  std::vector<kernels::int8::ActivationView> views_;
  std::vector<int64_t> tensor_offsets_, tensor_bytes_;  // each tensor's region in the arena (guards included)
  std::vector<Step> steps_;
  std::vector<std::unique_ptr<Buffer>> packed_;
  std::unique_ptr<Buffer> arena_, scratch_;
  size_t arena_bytes_ = 0, scratch_per_thread_ = 0;
  std::vector<float> input_inv_scale_;
};

}  // namespace grconv::quant
