// The int8 dispatch table itself: one row per built ISA, scalar first, slowest first, each row agreeing with
// isa_built(); the scalar set complete; int8_kernels() returning the rows and naming what is missing.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "kernels/cpu/cpu_features.hpp"
#include "kernels/int8/dispatch.hpp"

namespace grconv::kernels::int8 {
namespace {

int order_of(Isa isa) {
  for (int i = 0; i < int(std::size(kAllIsas)); ++i)
    if (kAllIsas[i] == isa) return i;
  return -1;
}

TEST(Int8DispatchTable, OneRowPerBuiltIsaSlowestFirst) {
  const auto sets = built_kernel_sets();
  ASSERT_FALSE(sets.empty());
  EXPECT_EQ(sets[0]->isa, Isa::scalar);
  for (size_t i = 1; i < sets.size(); ++i) EXPECT_LT(order_of(sets[i - 1]->isa), order_of(sets[i]->isa));
  for (Isa isa : kAllIsas) {
    int rows = 0;
    for (const Int8Kernels* set : sets) rows += set->isa == isa;
    EXPECT_EQ(rows, isa_built(isa) ? 1 : 0) << isa_name(isa);
    EXPECT_EQ(int8_isa_registered(isa), isa_built(isa)) << isa_name(isa);
  }
}

TEST(Int8DispatchTable, EveryAvailableIsaServesItsOwnRow) {
  for (const Int8Kernels* set : built_kernel_sets()) {
    if (!isa_supported_by_cpu(set->isa)) {
      EXPECT_THROW(int8_kernels(set->isa), std::invalid_argument) << isa_name(set->isa);
      continue;
    }
    EXPECT_EQ(&int8_kernels(set->isa), set) << isa_name(set->isa);
    EXPECT_EQ(&int8_kernels(std::string_view(isa_name(set->isa))), set) << isa_name(set->isa);
  }
}

TEST(Int8DispatchTable, ScalarSetIsTheReference) {
  const Int8Kernels& s = int8_kernels(Isa::scalar);
  EXPECT_STREQ(s.conv.name, "conv_u8s8__scalar");
  EXPECT_STREQ(s.conv_transpose.name, "conv_transpose_u8s8__scalar");
  EXPECT_STREQ(s.heads.name, "heads_u8s8_f32__scalar");
  EXPECT_STREQ(s.quantize_input_name, "quantize_input__scalar");
  EXPECT_EQ(s.conv.run, conv_ref);
  EXPECT_EQ(s.conv_transpose.run, conv_transpose_ref);
  EXPECT_EQ(s.heads.run, heads_ref);
  EXPECT_EQ(s.quantize_input, quantize_input_ref);
}

TEST(Int8DispatchTable, UnbuiltIsaIsAClearError) {
  for (Isa isa : kAllIsas) {
    if (isa_built(isa)) continue;
    try {
      int8_kernels(isa);
      ADD_FAILURE() << isa_name(isa) << " returned kernels without being built";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("was not built"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace grconv::kernels::int8
