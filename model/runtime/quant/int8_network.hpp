#pragma once
// The int8 executor behind the Network interface (load_network picks it for kind = int8 model files).
#include "model/runtime/quant/int8_executor.hpp"
#include "model/runtime/network.hpp"

namespace grconv::quant {

class Int8Network final : public Network {
 public:
  // options.isa: "auto" (GRCONV_ISA, else the best available), or a name (scalar, avx2, avxvnni, avx512vnni,
  // neon_dotprod); throws grconv::Error when that ISA is not built or not supported here.
  Int8Network(QuantizedModel model, const NetworkOptions& options);

  const Architecture& arch() const override { return executor_.model().arch; }
  std::string description() const override { return executor_.description(); }
  void run(const Tensor& input, NetworkOutputs& out) override { executor_.run(input, out); }
  kernels::ThreadPool* thread_pool() override { return &executor_.thread_pool(); }

  Int8Executor& executor() { return executor_; }

 private:
  Int8Executor executor_;
};

// The kernel table for an ISA request, with kernels' std::invalid_argument turned into grconv::Error.
const kernels::int8::Int8Kernels& int8_kernels_or_error(const std::string& isa);

}  // namespace grconv::quant
