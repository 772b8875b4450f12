// scripts/arm_estimate.py, the static ARM cycle model's extractor, on the aarch64 kernel objects compiled here:
// every hot loop it names is found, non-empty, holds its multiply-accumulate instruction and gets a cycle
// count from llvm-mca; the loops the boards run (dot products; plain NEON on cores without them) stay at ≥ 85 % of
// the Cortex-A76 issue limit in that model (docs/deploy.md). Skipped where the cross compiler, binutils, llvm-mca
// or /usr/bin/python3 is missing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include <unistd.h>

namespace {

bool have(const std::string& tool) { return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0; }

std::string llvm_mca() {
  for (const char* t : {"llvm-mca-14", "llvm-mca"})
    if (have(t)) return t;
  return "";
}

TEST(ArmEstimate, ExtractorFindsEveryHotLoopInTheCrossCompiledKernels) {
  for (const char* tool : {"aarch64-linux-gnu-g++", "aarch64-linux-gnu-objdump", "/usr/bin/python3"})
    if (!have(tool)) GTEST_SKIP() << tool << " is not installed (GRCONV_INSTALL_CROSS=1 scripts/setup.sh)";
  const std::string mca = llvm_mca();
  if (mca.empty()) GTEST_SKIP() << "llvm-mca-14 is not installed (Debian package llvm-14)";

  namespace fs = std::filesystem;
  const fs::path src = GRCONV_SOURCE_DIR;
  const fs::path dir = fs::temp_directory_path() / ("grconv_arm_estimate_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The flags of the cross build (Release, cmake/GrconvTargets.cmake's -march per file suffix).
  const std::map<std::string, std::string> march = {{"conv_neon.cpp", "armv8-a"},
                                                    {"conv_neon_dotprod.cpp", "armv8.2-a+dotprod"},
                                                    {"conv_neon_i8mm.cpp", "armv8.2-a+dotprod+i8mm"}};
  std::string compile;
  for (const auto& [file, arch] : march)
    compile += "aarch64-linux-gnu-g++ -std=c++20 -O3 -DNDEBUG -fPIC -DGRCONV_HAVE_NEON=1 -march=" + arch + " -I" +
               src.string() + " -c " + (src / "kernels/int8" / file).string() + " -o " +
               (dir / (file + ".o")).string() + " & ";
  ASSERT_EQ(std::system((compile + "wait").c_str()), 0) << "cross-compiling the NEON kernels failed";
  for (const auto& [file, arch] : march) ASSERT_TRUE(fs::exists(dir / (file + ".o"))) << file << " was not compiled";

  const fs::path out = dir / "loops.json";
  const std::string run = "/usr/bin/python3 " + (src / "scripts/arm_estimate.py").string() +
                          " loops --objdump aarch64-linux-gnu-objdump --mca " + mca + " --obj-dir " + dir.string() +
                          " --json " + out.string() + " >/dev/null";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  fs::remove_all(dir);

  // Every loop of the model, with the instruction that must be in it.
  const std::map<std::string, std::string> expected = {
      {"dotprod 2x7 (conv1-conv5)", "sdot"},           {"dotprod 1x12 (one block)", "sdot"},
      {"dotprod tap pairs 1x10 (heads)", "sdot"},      {"i8mm usmmla 16x6 (conv2-conv5)", "usmmla"},
      {"i8mm usmmla 8x8 (8-channel tails)", "usmmla"}, {"i8mm usdot 2x7 (conv1)", "sudot"},
      {"i8mm usdot 1x12 (one block)", "sudot"},        {"i8mm usdot tap pairs 1x10 (heads)", "sudot"},
      {"neon smlal 2x8 (conv1-conv5)", "smlal2"},      {"neon smlal 1x12 (one block)", "smlal2"},
      {"neon smlal tap pairs 1x10 (heads)", "smlal2"}};
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& l : j.at("loops")) by_name[l.at("loop").get<std::string>()] = l;
  for (const auto& [name, instruction] : expected) {
    SCOPED_TRACE(name);
    ASSERT_EQ(by_name.count(name), 1u) << "the extractor did not report this loop";
    const auto& l = by_name[name];
    EXPECT_GT(l.at("instructions").get<int>(), 4);
    EXPECT_GT(l.at("macs_per_iter").get<int>(), 0);
    EXPECT_GT(l.at("mix").value(instruction, 0), 0) << "no " << instruction << " in the loop: " << l.at("mix").dump();
    for (const char* cpu : {"cortex-a76", "cortex-a78", "cortex-a55", "neoverse-n1"}) {
      const auto& r = l.at("cores").at(cpu);
      EXPECT_GT(r.at("mca_cycles_per_iter").get<double>(), 1.0) << cpu;
      // Where llvm-mca and the SOG agree on the MAC instruction's rate (the A57 model the big cores run on),
      // the loop cannot beat the issue limit: more would be a miscount of MACs. The Cortex-A55 model issues
      // the indexed 128-bit forms at twice the SOG rate, so there the estimate caps at the limit instead.
      if (std::string(cpu) != "cortex-a55") {
        EXPECT_LE(r.at("mca_pct_of_limit").get<double>(), 100.5) << cpu << ": above the issue limit";
      }
    }
  }
  // The loops the boards run (neon_dotprod on Cortex-A76/A78; neon on cores without dot products): at least
  // 85 % of the issue limit in the model, and no broadcast from a general register left in the main loops.
  for (const char* name : {"dotprod 2x7 (conv1-conv5)", "dotprod tap pairs 1x10 (heads)",
                           "neon smlal 2x8 (conv1-conv5)", "neon smlal tap pairs 1x10 (heads)"}) {
    SCOPED_TRACE(name);
    EXPECT_GE(by_name[name].at("cores").at("cortex-a76").at("pct_of_limit").get<double>(), 84.5);
  }
  EXPECT_EQ(by_name["dotprod 2x7 (conv1-conv5)"].at("mix").value("dup", 0), 0);
  EXPECT_EQ(by_name["neon smlal 2x8 (conv1-conv5)"].at("mix").value("dup", 0), 0);
}

}  // namespace
