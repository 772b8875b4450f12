// PyTorch checkpoint import: the real legacy checkpoint against weights.npz, every container x content
// combination written the way torch.save writes it, and every way a checkpoint can be wrong.
#include "model/tools/import/import_checkpoint.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/shared_data.hpp"
#include "import/torch_writer.hpp"
#include "model/base/error.hpp"
#include "model/tools/import/sha256.hpp"
#include "model/tools/import/torch_checkpoint.hpp"
#include "model/runtime/io/npy.hpp"
#include "model/tools/io/reference_weights.hpp"

namespace grconv {
namespace {

using testing::Container;
using testing::Content;
using ::testing::HasSubstr;
using testing::SaveOptions;
using testing::TempDir;

const char* kModelDir = "models/grconvnet3_cornell_rgbd_ch16";

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string import_error(std::span<const uint8_t> bytes) {
  try {
    import_pytorch_checkpoint(bytes, "ckpt.pt");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "import succeeded, an error was expected";
  return {};
}

void expect_bit_exact(const ModelWeights& got, const ModelWeights& want) {
  EXPECT_EQ(got.arch, want.arch);
  ASSERT_EQ(got.tensors.size(), want.tensors.size());
  for (const auto& [key, t] : want.tensors) {
    auto it = got.tensors.find(key);
    ASSERT_NE(it, got.tensors.end()) << key;
    EXPECT_EQ(it->second.shape, t.shape) << key;
    ASSERT_EQ(it->second.data.size(), t.data.size()) << key;
    EXPECT_EQ(std::memcmp(it->second.data.data(), t.data.data(), t.data.size() * 4), 0) << key << " differs";
  }
}

std::string published_sha256(const std::string& file) {
  std::ifstream in(::grconv::testing::shared_path(std::string(kModelDir) + "/SHA256SUMS"));
  std::string digest, name;
  while (in >> digest >> name)
    if (name == file) return digest;
  return {};
}

// ---- the real checkpoint (skipped without ../shared) --------------------------------------------------

TEST(ImportReference, LegacyCheckpointMatchesWeightsNpzBitForBit) {
  GRCONV_REQUIRE_SHARED(std::string(kModelDir) + "/epoch_30_iou_0.97");
  const std::string dir = ::grconv::testing::reference_model_dir();
  const ImportedCheckpoint imported = import_pytorch_checkpoint(dir + "/epoch_30_iou_0.97");
  EXPECT_EQ(imported.weights.arch.channels, 16);
  EXPECT_EQ(imported.weights.arch.input_channels, 4);
  expect_bit_exact(imported.weights, read_weights_npz(dir + "/weights.npz"));
  EXPECT_EQ(parameter_count(imported.weights.arch), 479156);

  const auto& info = imported.metadata.at("import");
  EXPECT_EQ(info.at("format"), "pytorch-legacy");
  EXPECT_EQ(info.at("content"), "module inference.models.grconvnet3.GenerativeResnet");
  EXPECT_EQ(info.at("source_file"), "epoch_30_iou_0.97");
  EXPECT_EQ(info.at("source_bytes"), 1947087);
  EXPECT_EQ(info.at("source_sha256"), published_sha256("epoch_30_iou_0.97"));  // our SHA-256 == sha256sum's
  EXPECT_EQ(info.at("skipped").size(), 15u);                                   // the BN num_batches_tracked counters
  EXPECT_EQ(info.at("tensors"), 100);
}

TEST(ImportReference, AllShippedEpochsImportAndDiffer) {
  GRCONV_REQUIRE_SHARED(std::string(kModelDir) + "/epoch_17_iou_0.96");
  const std::string dir = ::grconv::testing::reference_model_dir();
  const auto e17 = import_pytorch_checkpoint(dir + "/epoch_17_iou_0.96");
  const auto e20 = import_pytorch_checkpoint(dir + "/epoch_20_iou_0.97");
  EXPECT_EQ(e17.metadata["import"]["source_sha256"], published_sha256("epoch_17_iou_0.96"));
  EXPECT_EQ(e20.metadata["import"]["source_sha256"], published_sha256("epoch_20_iou_0.97"));
  EXPECT_NE(e17.weights.at("conv1.weight").data, e20.weights.at("conv1.weight").data);
}

TEST(ImportReference, ModelFileKeepsWeightsAndProvenance) {
  GRCONV_REQUIRE_SHARED(std::string(kModelDir) + "/epoch_30_iou_0.97");
  const auto imported = import_pytorch_checkpoint(::grconv::testing::reference_model_dir() + "/epoch_30_iou_0.97");
  const auto bytes = serialize_model_file(imported_model_file(imported));
  const ModelFile file = parse_model_file(bytes, "imported.grcv");
  EXPECT_EQ(file.kind, ModelKind::float32);
  EXPECT_EQ(file.metadata, imported.metadata);
  expect_bit_exact(float_weights_from_model_file(file), imported.weights);
}

TEST(ImportReference, EveryTruncationIsRefused) {
  GRCONV_REQUIRE_SHARED(std::string(kModelDir) + "/epoch_30_iou_0.97");
  const auto bytes = read_bytes(::grconv::testing::reference_model_dir() + "/epoch_30_iou_0.97");
  const std::span<const uint8_t> all(bytes);
  std::vector<size_t> cuts;
  for (size_t n = 0; n < 23100; n += 23) cuts.push_back(n);               // through all five pickles
  for (size_t n = 23100; n < bytes.size(); n += 9973) cuts.push_back(n);  // through the storages
  cuts.push_back(bytes.size() - 1);
  for (size_t n : cuts) EXPECT_THROW(parse_torch_checkpoint(all.first(n), "cut"), Error) << "cut at " << n;
  EXPECT_THAT(import_error(all.first(bytes.size() - 1)), HasSubstr("truncated in storage"));
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_THAT(import_error(longer), HasSubstr("1 unexpected bytes after the last storage"));
}

TEST(ImportReference, CorruptStorageHeaderIsRefused) {
  GRCONV_REQUIRE_SHARED(std::string(kModelDir) + "/epoch_30_iou_0.97");
  auto bytes = read_bytes(::grconv::testing::reference_model_dir() + "/epoch_30_iou_0.97");
  // The first storage's u64 element count follows the storage-key pickle at offset 23023.
  uint64_t count;
  std::memcpy(&count, bytes.data() + 23023, 8);
  ASSERT_EQ(count, 36864u);  // res*.conv weights: 64*64*3*3
  count += 1;
  std::memcpy(bytes.data() + 23023, &count, 8);
  EXPECT_THAT(import_error(bytes), HasSubstr("holds 36865 elements, the pickle says 36864"));
}

TEST(ImportReference, ClassReplacedByOsSystemIsRefused) {
  GRCONV_REQUIRE_SHARED(std::string(kModelDir) + "/epoch_30_iou_0.97");
  auto bytes = read_bytes(::grconv::testing::reference_model_dir() + "/epoch_30_iou_0.97");
  const std::string from = "cinference.models.grconvnet3\nGenerativeResnet\n", to = "cos\nsystem\n";
  std::string text(bytes.begin(), bytes.end());
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);  // protocol-2 pickles have no frame lengths to fix up
  const std::vector<uint8_t> evil(text.begin(), text.end());
  EXPECT_THAT(import_error(evil), HasSubstr("refused pickle global 'os.system'"));
}

// ---- synthetic checkpoints in every layout (always run) -----------------------------------------------

struct Layout {
  Container container;
  Content content;
  Architecture arch;
};

class ImportLayout : public ::testing::TestWithParam<Layout> {};

TEST_P(ImportLayout, RoundTripsBitExactly) {
  const Layout layout = GetParam();
  TempDir tmp;
  const ModelWeights w = testing::synthetic_weights(layout.arch, 7);
  SaveOptions opt;
  opt.container = layout.container;
  opt.content = layout.content;
  const auto bytes = testing::save_checkpoint(w, opt, tmp);
  const ImportedCheckpoint imported = import_pytorch_checkpoint(bytes, "synthetic.pt");
  expect_bit_exact(imported.weights, w);
  const auto& info = imported.metadata.at("import");
  EXPECT_EQ(info.at("format"), layout.container == Container::zip ? "pytorch-zip" : "pytorch-legacy");
  EXPECT_EQ(info.at("content"), layout.content == Content::state_dict
                                    ? "state_dict"
                                    : "module inference.models.grconvnet3.GenerativeResnet");
  EXPECT_EQ(info.at("skipped").size(), 15u);
  EXPECT_EQ(info.at("source_sha256"), sha256_hex(bytes));
  if (layout.container == Container::zip) {
    EXPECT_EQ(info.at("details").at("archive_version"), 3);
  }
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, ImportLayout,
                         ::testing::Values(Layout{Container::zip, Content::state_dict, {8, 1, 4}},
                                           Layout{Container::zip, Content::module, {4, 3, 4}},
                                           Layout{Container::legacy, Content::state_dict, {4, 4, 4}},
                                           Layout{Container::legacy, Content::module, {8, 1, 4}},
                                           Layout{Container::zip, Content::state_dict, {16, 4, 4}},
                                           Layout{Container::legacy, Content::module, {16, 4, 4}}),
                         [](const auto& param_info) {
                           const Layout& l = param_info.param;
                           return std::string(l.container == Container::zip ? "Zip" : "Legacy") +
                                  (l.content == Content::module ? "Module" : "StateDict") + "C" +
                                  std::to_string(l.arch.channels) + "n" + std::to_string(l.arch.input_channels);
                         });

class ImportSynthetic : public ::testing::Test {
 protected:
  ModelWeights weights = testing::synthetic_weights({4, 4, 4}, 3);
  TempDir tmp;
  std::vector<uint8_t> save(const ModelWeights& w, SaveOptions opt = {}) {
    return testing::save_checkpoint(w, opt, tmp);
  }
  std::vector<uint8_t> save(SaveOptions opt = {}) { return save(weights, opt); }
};

TEST_F(ImportSynthetic, ZipTopLevelFolderMayHaveAnyName) {
  for (const std::string folder : {"epoch_30_model", "archive", ""}) {
    SaveOptions opt;
    opt.zip_folder = folder;
    const auto imported = import_pytorch_checkpoint(save(opt), "x.pt");
    expect_bit_exact(imported.weights, weights);
    EXPECT_EQ(imported.metadata["import"]["details"]["archive_folder"], folder);
  }
}

TEST_F(ImportSynthetic, ContiguousLayoutAndWithoutCountersToo) {
  SaveOptions opt;
  opt.strided_views = false;
  opt.num_batches_tracked = false;
  const auto imported = import_pytorch_checkpoint(save(opt), "x.pt");
  expect_bit_exact(imported.weights, weights);
  EXPECT_TRUE(imported.metadata["import"]["skipped"].empty());
}

TEST_F(ImportSynthetic, TrainingCheckpointWrapperAndDataParallelPrefix) {
  SaveOptions opt;
  opt.wrapper_key = "state_dict";
  opt.key_prefix = "module.";
  const auto imported = import_pytorch_checkpoint(save(opt), "x.pt");
  expect_bit_exact(imported.weights, weights);
  EXPECT_EQ(imported.metadata["import"]["details"]["wrapper_key"], "state_dict");
  EXPECT_EQ(imported.metadata["import"]["details"]["stripped_prefix"], "module.");
}

TEST_F(ImportSynthetic, MissingTensorIsNamed) {
  for (Container c : {Container::zip, Container::legacy}) {
    ModelWeights w = weights;
    w.tensors.erase("bn3.running_var");
    SaveOptions opt;
    opt.container = c;
    EXPECT_THAT(import_error(save(w, opt)), HasSubstr("missing tensors: bn3.running_var"));
  }
}

TEST_F(ImportSynthetic, ExtraTensorIsNamed) {
  ModelWeights w = weights;
  w.tensors["fc.weight"] = Tensor({3});
  SaveOptions opt;
  opt.content = Content::module;
  EXPECT_THAT(import_error(save(w, opt)), HasSubstr("unexpected tensors: fc.weight"));
}

TEST_F(ImportSynthetic, WrongShapeAndMissingConv1AreNamed) {
  ModelWeights w = weights;
  w.tensors["conv2.bias"] = Tensor({7});
  EXPECT_THAT(import_error(save(w)), HasSubstr("wrong shapes: conv2.bias [7] (expected [8])"));
  w = weights;
  w.tensors.erase("conv1.weight");
  EXPECT_THAT(import_error(save(w)), HasSubstr("no 'conv1.weight'"));
  w = weights;
  w.tensors["conv1.weight"] = Tensor({4, 2, 9, 9});  // n = 2 is not a GR-ConvNet input
  EXPECT_THAT(import_error(save(w)), HasSubstr("input channels n = 2"));
}

TEST_F(ImportSynthetic, NonFiniteWeightsAreRefused) {
  ModelWeights w = weights;
  w.tensors["res2.bn1.running_mean"].data[3] = std::nanf("");
  EXPECT_THAT(import_error(save(w)), HasSubstr("'res2.bn1.running_mean' contains NaN"));
}

TEST_F(ImportSynthetic, Int64TensorOtherThanTheCounterIsRefused) {
  SaveOptions opt;
  opt.counter_name = "steps";
  EXPECT_THAT(import_error(save(opt)), HasSubstr("is an int64 tensor (LongStorage)"));
}

TEST_F(ImportSynthetic, TruncatedZipIsRefused) {
  const auto bytes = save();
  const std::span<const uint8_t> all(bytes);
  for (size_t n = 0; n < bytes.size(); n += 101)
    EXPECT_THROW(import_pytorch_checkpoint(all.first(n), "cut"), Error) << n;
  EXPECT_THROW(import_pytorch_checkpoint(all.first(bytes.size() - 1), "cut"), Error);
}

TEST_F(ImportSynthetic, CorruptZipDataFailsItsCrc) {
  auto bytes = save();
  const Tensor& t = weights.at("conv3.weight");
  const auto* needle = reinterpret_cast<const uint8_t*>(t.data.data());
  auto it = std::search(bytes.begin(), bytes.end(), needle, needle + 64);
  ASSERT_NE(it, bytes.end());
  it[17] ^= 0x40;
  EXPECT_THAT(import_error(bytes), HasSubstr("corrupt"));
}

TEST_F(ImportSynthetic, LegacyCorruptionsAreRefused) {
  SaveOptions opt;
  opt.container = Container::legacy;
  const auto bytes = save(opt);
  std::vector<uint8_t> bad_magic = bytes;
  bad_magic[5] ^= 1;
  EXPECT_THAT(import_error(bad_magic), HasSubstr("legacy magic number missing"));
  const std::span<const uint8_t> all(bytes);
  for (size_t n = 0; n < bytes.size(); n += (n < 16000 ? 29 : 997))  // dense through the pickles
    EXPECT_THROW(import_pytorch_checkpoint(all.first(n), "cut"), Error) << n;
}

// Builds a zip checkpoint from explicit entries (for layouts the saver never produces).
std::vector<uint8_t> zip_of(const TempDir& tmp, const std::vector<uint8_t>& pickle,
                            std::vector<std::pair<std::string, std::vector<uint8_t>>> more = {}) {
  more.insert(more.begin(), {"archive/data.pkl", pickle});
  return testing::TorchSaver::zip_bytes(more, tmp);
}

TEST_F(ImportSynthetic, ZipWithMaliciousPickleIsRefused) {
  testing::PickleWriter p;
  p.proto(2).global("os", "system").str("echo pwned").op(0x85).reduce().stop();
  EXPECT_THAT(import_error(zip_of(tmp, p.bytes)), HasSubstr("refused pickle global 'os.system'"));
  testing::PickleWriter q;  // hidden one level down, inside an otherwise valid state_dict
  q.proto(2).ordered_dict().mark().str("conv1.weight").global("builtins", "exec").str("import os").op(0x85).reduce();
  q.setitems().stop();
  EXPECT_THAT(import_error(zip_of(tmp, q.bytes)), HasSubstr("refused pickle global 'builtins.exec'"));
}

TEST_F(ImportSynthetic, ZipStorageProblemsAreNamed) {
  testing::PickleWriter p;  // {"conv1.bias": tensor of 4 floats in storage "0"}
  p.proto(2).ordered_dict().mark().str("conv1.bias").global("torch._utils", "_rebuild_tensor_v2").mark();
  p.mark().str("storage").global("torch", "FloatStorage").str("0").str("cpu").integer(4).tuple().persid();
  p.integer(0).mark().integer(4).tuple().mark().integer(1).tuple().boolean(false).ordered_dict().tuple().reduce();
  p.setitems().stop();
  EXPECT_THAT(import_error(zip_of(tmp, p.bytes)), HasSubstr("storage '0' (archive/data/0) is missing"));
  EXPECT_THAT(import_error(zip_of(tmp, p.bytes, {{"archive/data/0", std::vector<uint8_t>(12)}})),
              HasSubstr("storage '0' has 12 bytes, expected 16"));
  // Complete and valid at the container level: now the architecture check speaks.
  EXPECT_THAT(import_error(zip_of(tmp, p.bytes, {{"archive/data/0", std::vector<uint8_t>(16)}})),
              HasSubstr("no 'conv1.weight'"));
  EXPECT_THAT(import_error(
                  zip_of(tmp, p.bytes,
                         {{"archive/data/0", std::vector<uint8_t>(16)}, {"archive/byteorder", {'b', 'i', 'g'}}})),
              HasSubstr("byte order 'big'"));
}

TEST_F(ImportSynthetic, TensorOutsideItsStorageIsRefused) {
  testing::PickleWriter p;  // size 4 with stride 2 needs 7 elements; the storage has 4
  p.proto(2).ordered_dict().mark().str("conv1.bias").global("torch._utils", "_rebuild_tensor_v2").mark();
  p.mark().str("storage").global("torch", "FloatStorage").str("0").str("cpu").integer(4).tuple().persid();
  p.integer(0).mark().integer(4).tuple().mark().integer(2).tuple().boolean(false).ordered_dict().tuple().reduce();
  p.setitems().stop();
  EXPECT_THAT(import_error(zip_of(tmp, p.bytes, {{"archive/data/0", std::vector<uint8_t>(16)}})),
              HasSubstr("element 6 lies outside its storage '0' of 4 elements"));
}

TEST_F(ImportSynthetic, NotACheckpointIsSaidPlainly) {
  const std::string text = "hello, I am not a checkpoint";
  EXPECT_THAT(import_error(std::vector<uint8_t>(text.begin(), text.end())), HasSubstr("not a PyTorch checkpoint"));
  EXPECT_THAT(import_error({}), HasSubstr("not a PyTorch checkpoint"));
  EXPECT_THAT(import_error(serialize_model_file(make_float_model_file(weights))), HasSubstr("already a grconv model"));
  write_npz(tmp / "w.npz", weights.tensors);  // a zip, but not torch.save's
  EXPECT_THAT(import_error(read_bytes(tmp / "w.npz")), HasSubstr("has no <folder>/data.pkl"));
  EXPECT_THAT(import_error(std::vector<uint8_t>{'P', 'K', 3, 4, 0, 0}), HasSubstr("not a readable zip archive"));
}

TEST_F(ImportSynthetic, RandomByteFlipsNeverCrash) {
  // Both containers, byte flips in the pickle-heavy front: an import either works or throws grconv::Error.
  for (Container c : {Container::zip, Container::legacy}) {
    SaveOptions opt;
    opt.container = c;
    opt.content = Content::module;
    const auto bytes = save(opt);
    uint32_t state = 99;
    for (int iter = 0; iter < 400; ++iter) {
      std::vector<uint8_t> m = bytes;
      for (int e = 0; e < 3; ++e) {
        state = state * 1664525u + 1013904223u;
        m[(state >> 8) % std::min<size_t>(m.size(), 20000)] ^= uint8_t(1u << (state % 8));
      }
      try {
        import_pytorch_checkpoint(m, "flipped");
      } catch (const Error&) {
      }
    }
  }
}

// A zip checkpoint whose one tensor 'w' views storage '0' of `numel` float32 elements; data/0 holds 16 bytes.
std::vector<uint8_t> checkpoint_with_storage_of(int64_t numel, const TempDir& tmp) {
  testing::PickleWriter p;
  p.proto(2).ordered_dict().str("w").global("torch._utils", "_rebuild_tensor_v2").mark();
  p.mark().str("storage").global("torch", "FloatStorage").str("0").str("cpu").integer(numel).tuple().persid();
  p.integer(0).mark().integer(4).tuple().mark().integer(1).tuple().boolean(false).ordered_dict().tuple().reduce();
  p.op('s').stop();
  return testing::TorchSaver::zip_bytes(
      {{"archive/data.pkl", p.bytes}, {"archive/data/0", std::vector<uint8_t>(16, 0)}}, tmp);
}

// A storage may not claim more elements than the largest tensor of a supported GR-ConvNet3 (2^29, twice
// 144 C^2 at C = 1024 or a 4-channel 8192^2 frame); one within the bound is read in chunks, so a short entry
// costs only its own bytes.
TEST(ImportLimits, StorageClaimingMoreThanAnyTensorNeedsIsRefusedBeforeReading) {
  TempDir tmp;
  EXPECT_THAT(import_error(checkpoint_with_storage_of(int64_t(1) << 32, tmp)),
              HasSubstr("storage '0' has 4294967296 elements, more than the 536870912 of the largest tensor"));
  EXPECT_THAT(import_error(checkpoint_with_storage_of((int64_t(1) << 29) + 1, tmp)),
              HasSubstr("has 536870913 elements, more than the 536870912"));
  EXPECT_THAT(import_error(checkpoint_with_storage_of(int64_t(1) << 28, tmp)),
              HasSubstr("storage '0' has 16 bytes, expected 1073741824"));
}

TEST(Sha256, KnownAnswers) {
  const std::string abc = "abc", empty, two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  auto hex = [](const std::string& s) { return sha256_hex({reinterpret_cast<const uint8_t*>(s.data()), s.size()}); };
  EXPECT_EQ(hex(abc), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hex(empty), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hex(two_blocks), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace grconv
