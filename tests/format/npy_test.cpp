// NumPy .npy / .npz edge cases: what numpy writes is read, what we write numpy can read, and malformed
// files fail with a reason.
#include "model/runtime/io/npy.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <zip.h>

#include <cstring>
#include <filesystem>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"

namespace grconv {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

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
  const auto b = parse_npy(numpy_file("{'descr':'<f4','fortran_order':False,'shape':(2,)}", raw<float>({7, 8}), 2),
                           "b");
  EXPECT_EQ(b.shape, (Shape{2}));
}

TEST(Npy, ZeroAndOneDimensionalShapes) {
  const auto scalar =
      parse_npy(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (), }", raw<float>({42.5f})), "s.npy");
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.to_float().data, std::vector<float>{42.5f});
  const auto vec = parse_npy(
      numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", raw<float>({1, 2, 3})), "v.npy");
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
      {"<f8", raw<double>({-0.5, 2.25}), {-0.5f, 2.25f}},
      {"|u1", raw<uint8_t>({0, 255}), {0, 255}},
      {"|i1", raw<int8_t>({-128, 7}), {-128, 7}},
      {"<i4", raw<int32_t>({-70000, 3}), {-70000, 3}},
      {"<i8", raw<int64_t>({-9, 1 << 20}), {-9, 1 << 20}},
      {"<u2", raw<uint16_t>({65535, 1}), {65535, 1}},
      {"|b1", raw<uint8_t>({1, 0}), {1, 0}},
      {"<u1", raw<uint8_t>({3, 4}), {3, 4}},
  };
  for (const Case& c : cases) {
    const auto a = parse_npy(
        numpy_file(std::string("{'descr': '") + c.descr + "', 'fortran_order': False, 'shape': (2,), }", c.data),
        c.descr);
    EXPECT_EQ(a.to_float().data, c.want) << c.descr;
  }
}

TEST(Npy, MalformedFilesNameTheProblem) {
  const auto good = numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                               raw<float>({1, 2, 3, 4, 5, 6}));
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
  EXPECT_THAT(npy_error(
                  numpy_file("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", raw<float>({1, 2, 3, 4}))),
              HasSubstr("Fortran-order arrays are not supported"));
  for (const char* descr : {">f4", "<c8", "<U3", "|O", "<f2", "<M8[s]"})
    EXPECT_THAT(npy_error(numpy_file(std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (1,), }",
                                     std::vector<uint8_t>(16))),
                HasSubstr("unsupported dtype '" + std::string(descr) + "'"))
        << descr;
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999,), }", {})),
              HasSubstr("absurd .npy dimension"));
}

// The header length comes from the file (up to 4 GiB in format 2 and 3): it is capped as numpy caps it, before
// the header is copied, and parsed without recursion (a regex over a long header overflowed the stack).
TEST(Npy, HeaderLongerThanNumpyWritesIsRefusedBeforeItIsRead) {
  std::vector<uint8_t> v2 = {0x93, 'N', 'U', 'M', 'P', 'Y', 2, 0, 0xff, 0xff, 0xff, 0xff};
  EXPECT_THAT(npy_error(v2), HasSubstr(".npy header of 4294967295 bytes (numpy writes at most 10000)"));
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }";
  for (const int major : {1, 2, 3}) {
    // Padded to exactly 10000 bytes (the largest accepted), then one more.
    const size_t preamble = major == 1 ? 10 : 12;
    std::string header = dict + std::string(kMaxNpyHeaderBytes - dict.size() - 1, ' ') + "\n";
    for (const size_t len : {kMaxNpyHeaderBytes, kMaxNpyHeaderBytes + 1}) {
      if (len > kMaxNpyHeaderBytes) header.insert(header.begin() + long(dict.size()), ' ');
      std::vector<uint8_t> f = {0x93, 'N', 'U', 'M', 'P', 'Y', uint8_t(major), 0};
      for (size_t b = 0; b < preamble - 8; ++b) f.push_back(uint8_t(len >> (8 * b)));
      f.insert(f.end(), header.begin(), header.end());
      const auto data = raw<float>({1, 2});
      f.insert(f.end(), data.begin(), data.end());
      if (len == kMaxNpyHeaderBytes) EXPECT_EQ(parse_npy(f, "x.npy").shape, Shape{2}) << major;
      else EXPECT_THAT(npy_error(f), HasSubstr("bytes (numpy writes at most 10000)")) << major;
    }
  }
  // What once recursed per character: a long run inside the shape's parentheses, and one long string.
  EXPECT_THAT(npy_error(numpy_file(
                  "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::string(9000, '(') + "), }", {})),
              HasSubstr("expected a dimension"));
  EXPECT_THAT(npy_error(
                  numpy_file("{'descr': '" + std::string(9000, 'x') + "', 'fortran_order': False, 'shape': (), }", {})),
              HasSubstr("unsupported dtype"));
}

TEST(Npy, HeaderDictIsParsedStrictly) {
  const auto data = raw<float>({1, 2, 3, 4, 5, 6});
  // numpy's own spellings: double quotes, no trailing comma, Python 2's long suffix.
  EXPECT_EQ(parse_npy(numpy_file(R"({"descr": "<f4", "fortran_order": False, "shape": (2L, 3L)})", data), "x").shape,
            (Shape{2, 3}));
  EXPECT_EQ(parse_npy(numpy_file("{'shape': (6,), 'fortran_order': False, 'descr': '<f4'}", data), "x").shape,
            Shape{6});
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (6,), 'x': 1, }", data)),
              HasSubstr("unexpected key 'x'"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (6,), }", data)),
              HasSubstr("key 'descr' given twice"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (6,), } junk", data)),
              HasSubstr("unexpected text after the dict"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': Maybe, 'shape': (6,), }", data)),
              HasSubstr("expected True or False"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, -3), }", data)),
              HasSubstr("negative .npy dimension"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4, 'fortran_order': False, 'shape': (6,), }", data)),
              HasSubstr("bad .npy header"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (6,)", data)),
              HasSubstr("expected ',' or '}'"));
}

// A shape beyond the largest tensor or camera frame a supported GR-ConvNet3 needs (2^29 elements) is refused
// from the header alone; within it, a file without the data is truncated, never a large allocation.
TEST(Npy, ShapeBeyondWhatTheNetworkNeedsIsRefusedFromTheHeader) {
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (536870913,), }", {})),
              HasSubstr("has 536870913 elements, more than any supported GR-ConvNet3 tensor or camera frame needs"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f8', 'fortran_order': False, 'shape': (8192, 8192, 9), }", {})),
              HasSubstr("more than any supported"));
  EXPECT_THAT(npy_error(numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (8192, 8192, 4), }", {})),
              HasSubstr("truncated .npy data (0 of 1073741824 bytes)"));
}

// An .npz member that inflates far beyond what its .npy header describes (a deflate bomb: 256 MiB of zeros
// compress to ~250 KB) is refused after the first chunk, with both sizes in the message.
TEST(Npy, NpzMemberInflatingBeyondItsHeaderIsRefusedEarly) {
  TempDir tmp;
  std::vector<uint8_t> member = numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }",
                                           raw<float>({1, 2}));
  const size_t described = member.size();
  member.resize(size_t(256) << 20, 0);
  const std::string path = tmp / "bomb.npz";
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  ASSERT_NE(z, nullptr);
  zip_source_t* src = zip_source_buffer(z, member.data(), member.size(), 0);
  ASSERT_GE(zip_file_add(z, "x.npy", src, ZIP_FL_OVERWRITE), 0);
  ASSERT_EQ(zip_close(z), 0);
  ASSERT_LT(std::filesystem::file_size(path), size_t(1) << 20);
  try {
    read_npz(path);
    ADD_FAILURE() << "the bomb was read";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("member 'x.npy' inflates to 268435456 bytes, but its .npy header "
                                                 "describes " +
                                                 std::to_string(described)));
  }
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
