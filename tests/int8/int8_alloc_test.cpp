// A frame through the int8 executor allocates nothing: every heap allocation in this test binary is counted
// (global operator new replaced below, all threads), and several frames after the first must add none.
#include <gtest/gtest.h>

#include "common/counting_new.hpp"
#include "int8_test_util.hpp"
#include "kernels/int8/dispatch.hpp"
#include "model/tools/quant/calibration.hpp"
#include "model/runtime/quant/int8_executor.hpp"
#include "model/tools/quant/quantizer.hpp"

using namespace grconv;
namespace tu = grconv::testing;
namespace k8 = grconv::kernels::int8;

TEST(Int8Executor, NoAllocationPerFrame) {
  const Architecture arch{8, 4, 4};
  const ModelWeights w = tu::random_weights(arch, 42);
  quant::Calibrator cal(w);
  cal.add_frame(tu::random_input(4, 32, 32, 1));
  const quant::QuantizedModel m = quant::quantize_model(w, cal.ranges({}));
  const Tensor a = tu::random_input(4, 32, 32, 2), b = tu::random_input(4, 32, 32, 3);
  for (kernels::Isa isa : kernels::available_isas())
    for (int threads : {1, 2}) {
      SCOPED_TRACE(::testing::Message() << kernels::isa_name(isa) << " x" << threads);
      quant::Int8Executor ex(m, k8::int8_kernels(isa), {threads, 32, 32});
      NetworkOutputs out;
      ex.run(a, out);  // first frame: sizes the caller's output maps
      const long before = grconv::testing::allocation_count();
      for (int frame = 0; frame < 4; ++frame) ex.run(frame % 2 ? a : b, out);
      EXPECT_EQ(grconv::testing::allocation_count() - before, 0) << "heap allocations in 4 frames";
    }
  // The counter does count: a sanity check that the replacement is live.
  const long before = grconv::testing::allocation_count();
  void* p = ::operator new(16);
  ::operator delete(p);
  EXPECT_EQ(grconv::testing::allocation_count() - before, 1);
}
