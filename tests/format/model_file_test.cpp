// The model file container (docs/model-format.md): round trips, and every way a file can be wrong fails
// with a message that names the problem.
#include "model/runtime/format/model_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"
#include "model/runtime/format/crc32.hpp"

namespace grconv {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// Header field offsets, as docs/model-format.md documents them.
constexpr size_t kVersionAt = 8, kHeaderSizeAt = 12, kKindAt = 16, kChannelsAt = 20, kInputsAt = 24, kHeadsAt = 28,
                 kCountAt = 32, kMetaSizeAt = 36, kTableAt = 40, kDataAt = 48, kFileSizeAt = 56, kHeaderSize = 64;

ModelWeights weights_for(const Architecture& arch) {
  ModelWeights w;
  w.arch = arch;
  float v = 0.0f;
  for (const auto& [key, shape] : expected_tensor_shapes(arch)) {
    Tensor t(shape);
    for (float& x : t.data) x = (v += 0.001f);
    w.tensors[key] = std::move(t);
  }
  return w;
}

std::vector<uint8_t> float_file(const Architecture& arch = {4, 4, 4}) {
  return serialize_model_file(make_float_model_file(weights_for(arch), {{"note", "vvvv"}}));
}

template <typename T>
void patch(std::vector<uint8_t>& bytes, size_t at, T value) {
  std::memcpy(bytes.data() + at, &value, sizeof value);
}
template <typename T>
T peek(const std::vector<uint8_t>& bytes, size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}
void fix_crc(std::vector<uint8_t>& bytes) {
  patch<uint32_t>(bytes, bytes.size() - 4, crc32(bytes.data(), bytes.size() - 4));
}

std::string parse_error(const std::vector<uint8_t>& bytes) {
  try {
    parse_model_file(bytes, "m.grcv");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsing succeeded, an error was expected";
  return {};
}

std::string weights_error(const std::vector<uint8_t>& bytes) {
  try {
    float_weights_from_model_file(parse_model_file(bytes, "m.grcv"));
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "loading the weights succeeded, an error was expected";
  return {};
}

// Position of the first tensor-table entry's fields (name "bn1.bias", rank 1).
struct FirstEntry {
  size_t dtype, rank, dim0, offset, nbytes;
};
FirstEntry first_entry(const std::vector<uint8_t>& bytes) {
  const size_t name_len = peek<uint16_t>(bytes, kHeaderSize);
  const size_t dtype = kHeaderSize + 2 + name_len;
  return {dtype, dtype + 1, dtype + 2, dtype + 10, dtype + 18};
}

TEST(ModelFile, FloatRoundTripIsExact) {
  TempDir tmp;
  const ModelWeights w = weights_for({8, 3, 4});
  const ModelFile file = make_float_model_file(w, {{"import", {{"source_file", "x.pt"}}}});
  write_model_file(tmp / "m.grcv", file);
  const ModelFile back = read_model_file(tmp / "m.grcv");
  EXPECT_EQ(back.kind, ModelKind::float32);
  EXPECT_EQ(back.arch, w.arch);
  EXPECT_EQ(back.metadata, file.metadata);
  ASSERT_EQ(back.tensors.size(), file.tensors.size());
  for (const auto& [name, t] : file.tensors) {
    EXPECT_EQ(back.tensors.at(name).shape, t.shape) << name;
    EXPECT_EQ(back.tensors.at(name).bytes, t.bytes) << name;
  }
  const ModelWeights loaded = load_float_weights(tmp / "m.grcv");
  for (const auto& [key, t] : w.tensors) EXPECT_EQ(loaded.at(key).data, t.data) << key;
  EXPECT_EQ(serialize_model_file(back), serialize_model_file(file));  // byte-stable
  EXPECT_EQ(model_file_hash(tmp / "m.grcv").size(), 8u);
}

TEST(ModelFile, LayoutIsAsDocumented) {
  const auto bytes = float_file();
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "GRCVMODL");
  EXPECT_EQ(peek<uint32_t>(bytes, kVersionAt), kModelFormatVersion);
  EXPECT_EQ(peek<uint32_t>(bytes, kHeaderSizeAt), 64u);
  EXPECT_EQ(peek<uint32_t>(bytes, kKindAt), 0u);
  EXPECT_EQ(peek<uint32_t>(bytes, kChannelsAt), 4u);
  EXPECT_EQ(peek<uint32_t>(bytes, kInputsAt), 4u);
  EXPECT_EQ(peek<uint32_t>(bytes, kHeadsAt), 4u);
  EXPECT_EQ(peek<uint32_t>(bytes, kCountAt), uint32_t(expected_tensor_shapes({4, 4, 4}).size()));
  EXPECT_EQ(peek<uint32_t>(bytes, kMetaSizeAt), std::string(R"({"note":"vvvv"})").size());
  EXPECT_EQ(peek<uint64_t>(bytes, kTableAt), 64u);
  EXPECT_EQ(peek<uint64_t>(bytes, kDataAt) % 64, 0u);
  EXPECT_EQ(peek<uint64_t>(bytes, kFileSizeAt), bytes.size());
  EXPECT_EQ(peek<uint32_t>(bytes, bytes.size() - 4), crc32(bytes.data(), bytes.size() - 4));
  const FirstEntry e = first_entry(bytes);
  EXPECT_EQ(std::string(bytes.begin() + kHeaderSize + 2, bytes.begin() + long(e.dtype)), "bn1.bias");
  EXPECT_EQ(bytes[e.dtype], uint8_t(NpyDtype::f32));
  EXPECT_EQ(bytes[e.rank], 1u);
  EXPECT_EQ(peek<uint64_t>(bytes, e.dim0), 4u);
  EXPECT_EQ(peek<uint64_t>(bytes, e.offset), 0u);
  EXPECT_EQ(peek<uint64_t>(bytes, e.nbytes), 16u);
}

TEST(ModelFile, Int8ContainerRoundTrip) {
  ModelFile file;
  file.kind = ModelKind::int8;
  file.arch = {16, 4, 4};
  file.metadata = {{"quantization", {{"conv1", {{"input_scale", 0.0078125}}}}}};
  NpyArray w8{NpyDtype::i8, {16, 4, 9, 9}, std::vector<uint8_t>(16 * 4 * 81, 0xfe)};
  NpyArray b32{NpyDtype::i32, {16}, std::vector<uint8_t>(64, 0x01)};
  file.tensors["conv1.weight"] = w8;
  file.tensors["conv1.bias"] = b32;
  const ModelFile back = parse_model_file(serialize_model_file(file), "q.grcv");
  EXPECT_EQ(back.kind, ModelKind::int8);
  EXPECT_EQ(back.tensors.at("conv1.weight").dtype, NpyDtype::i8);
  EXPECT_EQ(back.tensors.at("conv1.weight").bytes, w8.bytes);
  EXPECT_EQ(back.tensors.at("conv1.bias").dtype, NpyDtype::i32);
  EXPECT_EQ(back.metadata, file.metadata);
  EXPECT_THAT(weights_error(serialize_model_file(file)), HasSubstr("holds an int8 model, expected float32"));
}

TEST(ModelFile, TruncatedFilesNameTheProblem) {
  const auto bytes = float_file({1, 1, 4});
  EXPECT_THAT(parse_error({bytes.begin(), bytes.end() - 1}),
              HasSubstr("truncated (" + std::to_string(bytes.size() - 1) + " of " + std::to_string(bytes.size()) +
                        " bytes)"));
  EXPECT_THAT(parse_error({bytes.begin(), bytes.begin() + 30}), HasSubstr("truncated while reading"));
  EXPECT_THAT(parse_error({bytes.begin(), bytes.begin() + 4}), HasSubstr("bad magic"));
  for (size_t n = 0; n < bytes.size(); ++n)
    EXPECT_THROW(parse_model_file(std::span(bytes).first(n), "cut"), Error) << "cut at " << n;
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_THAT(parse_error(longer), HasSubstr("1 trailing bytes"));
}

TEST(ModelFile, CorruptByteFailsTheCrc) {
  const auto good = float_file();
  for (size_t at : {size_t(70), good.size() / 2, good.size() - 5}) {
    auto bytes = good;
    bytes[at] ^= 0x01;
    EXPECT_THAT(parse_error(bytes), HasSubstr("corrupt (CRC-32 mismatch)")) << "byte " << at;
  }
  auto bytes = good;
  bytes.back() ^= 0x80;  // the CRC itself
  EXPECT_THAT(parse_error(bytes), HasSubstr("CRC-32 mismatch"));
}

TEST(ModelFile, WrongMagicVersionAndKind) {
  auto bytes = float_file();
  bytes[3] = 'X';
  EXPECT_THAT(parse_error(bytes), HasSubstr("not a grconv model file (bad magic"));
  bytes = float_file();
  patch<uint32_t>(bytes, kVersionAt, 2);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("unsupported model format version 2 (this build reads 1)"));
  bytes = float_file();
  patch<uint32_t>(bytes, kHeaderSizeAt, 72);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("bad header size 72"));
  bytes = float_file();
  patch<uint32_t>(bytes, kKindAt, 7);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("unknown model kind 7"));
}

TEST(ModelFile, WrongArchitectureIsNamed) {
  // C=16 weights in a file whose header claims C=32: the container is intact, the weights do not fit.
  auto bytes = float_file({16, 4, 4});
  patch<uint32_t>(bytes, kChannelsAt, 32);
  fix_crc(bytes);
  EXPECT_NO_THROW(parse_model_file(bytes, "m.grcv"));
  const std::string msg = weights_error(bytes);
  EXPECT_THAT(msg, HasSubstr("weights do not match GR-ConvNet3 C=32 n=4"));
  EXPECT_THAT(msg, HasSubstr("wrong shapes: bn1.bias [16] (expected [32])"));
  // n = 2 and heads = 5 are no GR-ConvNet3 at all: refused while parsing.
  bytes = float_file();
  patch<uint32_t>(bytes, kInputsAt, 2);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("input channels n = 2 (must be 1, 3 or 4)"));
  bytes = float_file();
  patch<uint32_t>(bytes, kHeadsAt, 5);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("heads = 5"));
  bytes = float_file();
  patch<uint32_t>(bytes, kChannelsAt, 0);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("channel size C = 0"));
  // A model with a tensor missing never gets written in the first place.
  ModelWeights w = weights_for({4, 4, 4});
  w.tensors.erase("conv3.bias");
  try {
    make_float_model_file(w);
    ADD_FAILURE() << "an incomplete model was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing tensors: conv3.bias"));
  }
}

TEST(ModelFile, BadTensorTableEntriesAreNamed) {
  const auto good = float_file();
  const FirstEntry e = first_entry(good);
  auto bytes = good;
  bytes[e.dtype] = 99;
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("tensor 'bn1.bias' has unknown dtype"));
  bytes = good;
  patch<uint64_t>(bytes, e.nbytes, 20);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("tensor 'bn1.bias' size 20 does not match its shape [4]"));
  bytes = good;
  patch<uint64_t>(bytes, e.offset, uint64_t(1) << 40);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("tensor 'bn1.bias' lies outside the file"));
  bytes = good;
  patch<uint64_t>(bytes, e.dim0, uint64_t(1) << 36);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("absurd dimension"));
  bytes = good;
  patch<uint32_t>(bytes, kCountAt, 100000);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("implausible tensor count 100000"));
  bytes = good;
  patch<uint64_t>(bytes, kTableAt, 8);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("bad section offsets"));
}

// Each dimension within its limit, the product of the non-zero ones far beyond any tensor: shape_numel would
// multiply 2^32 by 2^32 (int64 overflow, undefined) before it reached the 0.
TEST(ModelFile, DimensionsWhoseProductOverflowsAreRefusedEvenWithAZero) {
  ModelFile f;
  NpyArray a;
  a.shape = {1, 1, 0};
  f.tensors["a"] = a;
  const auto good = serialize_model_file(f);
  EXPECT_EQ(parse_model_file(good, "m.grcv").tensors.at("a").shape, (Shape{1, 1, 0}));
  const FirstEntry e = first_entry(good);
  ASSERT_EQ(good[e.rank], 3);
  auto bytes = good;
  patch<uint64_t>(bytes, e.dim0, uint64_t(1) << 32);
  patch<uint64_t>(bytes, e.dim0 + 8, uint64_t(1) << 32);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("tensor 'a' has shape [4294967296, 4294967296, 0], more than the "
                                            "536870912 elements of the largest supported GR-ConvNet3 tensor"));
  bytes = good;  // one dimension of 2^30 and a 0: empty, but no GR-ConvNet3 tensor has such a dimension either
  patch<uint64_t>(bytes, e.dim0, uint64_t(1) << 30);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("more than the 536870912 elements"));
  bytes = good;
  patch<uint64_t>(bytes, e.dim0, uint64_t(1) << 29);
  fix_crc(bytes);
  EXPECT_EQ(parse_model_file(bytes, "m.grcv").tensors.at("a").shape, (Shape{int64_t(1) << 29, 1, 0}));
}

TEST(ModelFile, BadMetadataIsNamed) {
  auto bytes = float_file();
  const std::string text(bytes.begin(), bytes.end());
  const size_t at = text.find(R"({"note":"vvvv"})");
  ASSERT_NE(at, std::string::npos);
  bytes[at] = 'x';
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("metadata is not JSON"));
  bytes = float_file();
  patch<uint32_t>(bytes, kMetaSizeAt, 1u << 30);
  fix_crc(bytes);
  EXPECT_THAT(parse_error(bytes), HasSubstr("metadata block overruns the data section"));
}

TEST(ModelFile, MissingFileAndRandomFlipsNeverCrash) {
  EXPECT_THROW(read_model_file("/nonexistent/m.grcv"), Error);
  const auto good = float_file({1, 1, 4});
  uint32_t state = 5;
  for (int iter = 0; iter < 2000; ++iter) {  // corrupt the header/table, re-sign, and parse
    auto bytes = good;
    state = state * 1664525u + 1013904223u;
    bytes[(state >> 8) % 2048] ^= uint8_t(1u << (state % 8));
    fix_crc(bytes);
    try {
      float_weights_from_model_file(parse_model_file(bytes, "flip"));
    } catch (const Error&) {
    }
  }
}

}  // namespace
}  // namespace grconv
