#include "model/runtime/quant/int8_network.hpp"

#include <stdexcept>

#include "model/base/error.hpp"

namespace grconv::quant {

const kernels::int8::Int8Kernels& int8_kernels_or_error(const std::string& isa) {
  try {
    return kernels::int8::int8_kernels(isa);
  } catch (const std::invalid_argument& e) {
    throw Error(std::string("--isa ") + (isa.empty() ? "auto" : isa) + ": " + e.what());
  }
}

Int8Network::Int8Network(QuantizedModel model, const NetworkOptions& options)
    : executor_(std::move(model), int8_kernels_or_error(options.isa), ExecutorOptions{options.threads}) {}

}  // namespace grconv::quant
