// `grconv train` in every build (docs/training.md): without LibTorch the command exists, exits 1 and says how
// to build it in; with LibTorch it takes the training options and refuses to start without its required ones.
// (The training itself: training_test.cpp, LibTorch builds only.)
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "common/child_process.hpp"
#include "common/program_test.hpp"
#include "common/shared_data.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

struct Ran {
  int code;
  std::string out, err;
};

Ran grconv(const TempDir& dir, std::vector<std::string> args) {
  static int n = 0;
  args.insert(args.begin(), program("grconv"));
  const std::string base = dir / ("grconv" + std::to_string(n++));
  ChildProcess p(args, base + ".out", base + ".err");
  const int code = p.wait(60s);
  return {code, p.out(), p.err()};
}

// A complete command line: only the missing LibTorch can stop it.
std::vector<std::string> train_args(const TempDir& dir) {
  return {"train", "--dataset", "synthetic", "--root", dir / "data", "--out", dir / "model.grcv", "--epochs", "1"};
}

#ifndef GRCONV_HAVE_TRAINING

TEST(Training, WithoutLibTorchGrconvTrainExits1AndSaysHowToBuildItIn) {
  TempDir dir;
  const Ran r = grconv(dir, train_args(dir));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("grconv: error: training was not built into this grconv"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("GRCONV_INSTALL_TRAINING=1 scripts/setup.sh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-DGRCONV_WITH_TRAINING=ON"), std::string::npos) << r.err;
  const Ran help = grconv(dir, {"--help"});
  EXPECT_EQ(help.code, 0) << help.err;
  EXPECT_NE(help.out.find("train"), std::string::npos) << "the command is listed: " << help.out;
  EXPECT_NE(help.out.find("not built: needs -DGRCONV_WITH_TRAINING=ON"), std::string::npos) << help.out;
}

#else  // GRCONV_HAVE_TRAINING

TEST(Training, GrconvTrainListsItsOptionsAndNeedsRootAndOut) {
  TempDir dir;
  const Ran help = grconv(dir, {"train", "--help"});
  EXPECT_EQ(help.code, 0) << help.err;
  for (const char* option : {"--dataset", "--root", "--out", "--epochs", "--checkpoints", "--resume"})
    EXPECT_NE(help.out.find(option), std::string::npos) << option << " in " << help.out;
  for (const char* missing : {"--root", "--out"}) {
    std::vector<std::string> args = train_args(dir);
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == missing) args.erase(args.begin() + long(i), args.begin() + long(i) + 2);
    const Ran r = grconv(dir, args);
    EXPECT_NE(r.code, 0) << missing;
    EXPECT_NE((r.out + r.err).find(missing), std::string::npos) << "names the missing option: " << r.out << r.err;
  }
}

#endif  // GRCONV_HAVE_TRAINING

}  // namespace
}  // namespace grconv::testing
