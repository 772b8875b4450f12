// Bugs fuzz/ found (scripts/fuzz.sh, ASan + UBSan), kept as regressions; the crashing inputs are also seeds in
// fuzz/corpus/<target>/regression_*.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/counting_new.hpp"  // this binary's operator new counts (largest_allocation)

#include "model/base/error.hpp"
#include "model/runtime/io/npy.hpp"

namespace grconv {
namespace {

// fuzz_npy: a float32 array with a zero dimension passed a null buffer to memcpy (undefined even for 0 bytes).
TEST(FuzzRegressions, EmptyFloatArrayConvertsToAnEmptyTensor) {
  NpyArray a;
  a.dtype = NpyDtype::f32;
  a.shape = {0, 3};
  const NpyArray back = parse_npy(serialize_npy(a), "empty.npy");
  const Tensor t = back.to_float();
  EXPECT_EQ(t.shape, (Shape{0, 3}));
  EXPECT_TRUE(t.data.empty());
  NpyArray i;
  i.dtype = NpyDtype::i64;
  i.shape = {3, 0};
  EXPECT_TRUE(parse_npy(serialize_npy(i), "empty_i64.npy").to_float().data.empty());
}

std::vector<uint8_t> npy_with_shape(const std::string& shape) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape + ", }";
  header.resize(118, ' ');
  header += '\n';
  std::string file = std::string("\x93NUMPY\x01\x00", 8) + char(header.size()) + '\0' + header;
  file.append(24, '\0');  // 6 floats
  return {file.begin(), file.end()};
}

// fuzz_npy: a dimension too long for int64 escaped as std::out_of_range; dimensions whose product overflows
// (each within the per-dimension limit) must not wrap around to a small size either.
TEST(FuzzRegressions, NpyDimensionsBeyondInt64OrOverflowingTogetherAreErrors) {
  EXPECT_THROW(parse_npy(npy_with_shape("(99999999999999999999999, 3)"), "huge.npy"), Error);
  EXPECT_THROW(parse_npy(npy_with_shape("(1099511627776, 1099511627776, 16)"), "overflow.npy"), Error);
  EXPECT_THROW(parse_npy(npy_with_shape("(4294967296, 4294967296)"), "wrap.npy"), Error);  // 2^64 elements
  EXPECT_EQ(parse_npy(npy_with_shape("(2, 3)"), "ok.npy").shape, (Shape{2, 3}));
  EXPECT_THROW(parse_npy(npy_with_shape("(1099511627776, 1099511627776, 0)"), "absurd_empty.npy"), Error);
  const NpyArray empty = parse_npy(npy_with_shape("(1099511627776, 0)"), "empty.npy");
  EXPECT_TRUE(empty.bytes.empty());
  EXPECT_TRUE(empty.to_float().data.empty());
}

// fuzz_npz: a 369-byte archive whose member claims 4 GB made read_npz allocate the claimed size up front.
TEST(FuzzRegressions, NpzMemberClaimingGigabytesIsRefusedWithoutAllocatingThem) {
  const std::string path = GRCONV_SOURCE_DIR "/fuzz/corpus/npz/regression_member_claims_4gb.npz";
  ASSERT_LT(std::filesystem::file_size(path), 1024u);
  testing::reset_largest_allocation();
  EXPECT_THROW(read_npz(path), Error);
  // Nothing near the claimed 4 GB was asked for (read_npz reserves at most 16 MiB before it has read any data).
  EXPECT_LE(testing::largest_allocation(), size_t{1} << 24) << "bytes in one allocation";
}

}  // namespace
}  // namespace grconv
