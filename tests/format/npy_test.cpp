// NumPy .npy / .npz edge cases: what numpy writes is read, what we write numpy can read, and malformed
// files fail with a reason.
#include "model/runtime/io/npy.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"

namespace grconv {
namespace {

using testing::TempDir;
using ::testing::HasSubstr;

// An .npy byte image exactly as numpy.save writes it (v1.0, header padded to 64 with spaces and '\n').
std::vector<uint8_t> numpy_file(const std::string& dict, const std::vector<uint8_t>& data, int major = 1) {
  std::string header = dict;
  const size_t preamble = major == 1 ? 10 : 12;
  header.append((64 - (preamble + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', uint8_t(major), 0};
  out.push_back(uint8_t(header.size() & 0xff));
  out.push_back(uint8_t(header.size() >> 8));
  if (major != 1) out.push_back(0), out.push_back(0);
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

template <typename T>
std::vector<uint8_t> raw(std::initializer_list<T> values) {
  std::vector<uint8_t> out(values.size() * sizeof(T));
  std::memcpy(out.data(), values.begin(), out.size());
  return out;
}

std::string npy_error(const std::vector<uint8_t>& bytes) {
  try {
    parse_npy(bytes, "x.npy");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsing succeeded, an error was expected";
  return {};
}

std::string header_of(const std::vector<uint8_t>& npy) {
  const size_t len = size_t(npy[8]) | size_t(npy[9]) << 8;
  return std::string(npy.begin() + 10, npy.begin() + 10 + long(len));
}

TEST(Npy, ReadsWhatNumpyWrites) {
  const auto a = parse_npy(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                                      raw<float>({1, 2, 3, 4, 5, 6})),
                           "a.npy");
  EXPECT_EQ(a.shape, (Shape{2, 3}));
  EXPECT_EQ(a.to_float().data, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  // numpy >= 2 omits the space after commas in some versions; v2.0 headers have a 4-byte length.
  const auto b = parse_npy(numpy_file("{'descr':'<f4','fortran_order':False,'shape':(2,)}", raw<float>({7, 8}), 2), "b");
  EXPECT_EQ(b.shape, (Shape{2}));
}

TEST(Npy, ZeroAndOneDimensionalShapes) {
  const auto scalar = parse_npy(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (), }",
                                           raw<float>({42.5f})),
                                "s.npy");
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.to_float().data, std::vector<float>{42.5f});
  const auto vec = parse_npy(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }",
                                        raw<float>({1, 2, 3})),
                             "v.npy");
  EXPECT_EQ(vec.shape, Shape{3});
  const auto empty = parse_npy(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (0, 4), }", {}), "e");
  EXPECT_EQ(empty.shape, (Shape{0, 4}));
  EXPECT_TRUE(empty.bytes.empty());
}

TEST(Npy, WritesHeadersNumpyCanParse) {
  // numpy reads the header with ast.literal_eval: a 1-tuple must be "(3,)", a 0-d shape "()".
  EXPECT_THAT(header_of(serialize_npy(make_npy(Tensor({3})))), HasSubstr("'shape': (3,)"));
  EXPECT_THAT(header_of(serialize_npy(make_npy(Tensor({2, 3, 4})))), HasSubstr("'shape': (2, 3, 4)"));
  EXPECT_THAT(header_of(serialize_npy(make_npy(Tensor(Shape{})))), HasSubstr("'shape': ()"));
  for (const Shape& s : {Shape{}, Shape{3}, Shape{2, 3, 4}}) {
    const auto bytes = serialize_npy(make_npy(Tensor(s, 1.5f)));
    EXPECT_EQ(bytes.size() % 64, size_t(shape_numel(s) * 4) % 64) << "header not padded to 64";
    const auto back = parse_npy(bytes, "round");
    EXPECT_EQ(back.shape, s);
    EXPECT_EQ(back.to_float().data, std::vector<float>(size_t(shape_numel(s)), 1.5f));
  }
}

TEST(Npy, EverySupportedDtypeConverts) {
  struct Case {
    const char* descr;
    std::vector<uint8_t> data;
    std::vector<float> want;
  };
  const Case cases[] = {
      {"<f8", raw<double>({-0.5, 2.25}), {-0.5f, 2.25f}}, {"|u1", raw<uint8_t>({0, 255}), {0, 255}},
      {"|i1", raw<int8_t>({-128, 7}), {-128, 7}},          {"<i4", raw<int32_t>({-70000, 3}), {-70000, 3}},
      {"<i8", raw<int64_t>({-9, 1 << 20}), {-9, 1 << 20}}, {"<u2", raw<uint16_t>({65535, 1}), {65535, 1}},
      {"|b1", raw<uint8_t>({1, 0}), {1, 0}},               {"<u1", raw<uint8_t>({3, 4}), {3, 4}},
  };
  for (const Case& c : cases) {
    const auto a = parse_npy(numpy_file(std::string("{'descr': '") + c.descr + "', 'fortran_order': False, 'shape': (2,), }",
                                        c.data),
                             c.descr);
    EXPECT_EQ(a.to_float().data, c.want) << c.descr;
  }
}

TEST(Npy, MalformedFilesNameTheProblem) {
  const auto good = numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", raw<float>({1, 2, 3, 4, 5, 6}));
  EXPECT_THAT(npy_error({good.begin(), good.end() - 1}), HasSubstr("truncated .npy data (23 of 24 bytes)"));
  EXPECT_THAT(npy_error({good.begin(), good.begin() + 40}), HasSubstr("truncated .npy header"));
  EXPECT_THAT(npy_error({good.begin(), good.begin() + 5}), HasSubstr("bad magic"));
  auto bad_magic = good;
  bad_magic[1] = 'n';
  EXPECT_THAT(npy_error(bad_magic), HasSubstr("not a .npy file (bad magic)"));
  auto version = good;
  version[6] = 4;
  EXPECT_THAT(npy_error(version), HasSubstr("unsupported .npy version 4"));
  EXPECT_THAT(npy_error(numpy_file("{'fortran_order': False, 'shape': (2,), }", raw<float>({1, 2}))),
              HasSubstr("header has no descr"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'shape': (2,), }", raw<float>({1, 2}))),
              HasSubstr("header has no fortran_order"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, }", raw<float>({1, 2}))),
              HasSubstr("header has no shape"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }",
                                   raw<float>({1, 2, 3, 4}))),
              HasSubstr("Fortran-order arrays are not supported"));
  for (const char* descr : {">f4", "<c8", "<U3", "|O", "<f2", "<M8[s]"})
    EXPECT_THAT(npy_error(numpy_file(std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (1,), }",
                                     std::vector<uint8_t>(16))),
                HasSubstr("unsupported dtype '" + std::string(descr) + "'"))
        << descr;
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999,), }", {})),
              HasSubstr("absurd .npy dimension"));
}

TEST(Npy, FilesAndNpzRoundTrip) {
  TempDir tmp;
  Tensor t({2, 2});
  t.data = {1, -2, 3.5f, 0};
  write_npy(tmp / "t.npy", t);
  EXPECT_EQ(read_npy_float(tmp / "t.npy").data, t.data);
  write_npz(tmp / "a.npz", {{"x", t}, {"y", Tensor({3}, 2.0f)}});
  const auto arrays = read_npz(tmp / "a.npz");
  ASSERT_EQ(arrays.size(), 2u);
  EXPECT_EQ(arrays.at("x").to_float().data, t.data);
  EXPECT_EQ(arrays.at("y").shape, Shape{3});
  EXPECT_THROW(read_npy(tmp / "missing.npy"), Error);
  EXPECT_THROW(read_npz(tmp / "t.npy"), Error);  // not a zip
}

}  // namespace
}  // namespace grconv
