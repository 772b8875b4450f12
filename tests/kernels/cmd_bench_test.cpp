// `grconv bench --json` through the built program: the report has every key docs/performance.md lists, with values
// that agree with each other; bad usage fails with a reason. Three frames of random C = 16 weights: fast.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/sanitizers.hpp"
#include "common/shared_data.hpp"
#include "kernels/cpu/cpu_features.hpp"

namespace grconv {
namespace {

namespace fs = std::filesystem;

int run_grconv(const std::string& args) {
  const std::string cmd = std::string(GRCONV_BIN_DIR "/grconv ") + args + " >/dev/null 2>&1";
  return std::system(cmd.c_str());
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(GrconvBench, JsonReportHasEveryStageAndConsistentNumbers) {
  if (!fs::exists(GRCONV_BIN_DIR "/grconv")) GTEST_SKIP() << "grconv is not built";
  testing::TempDir dir;
  const std::string out = dir / "bench.json";
  ASSERT_EQ(run_grconv("bench --channels 16 --threads 2 --frames 3 --warmup 1 --json " + out), 0);
  const nlohmann::json j = read_json(out);
  for (const char* key : {"isa", "threads", "channels", "median_ms", "p99_ms", "gmac_per_s", "peak_gmac_per_s"})
    ASSERT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["isa"].is_string());
  EXPECT_FALSE(j["isa"].get<std::string>().empty());
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["channels"], 16);
  for (const char* table : {"median_ms", "p99_ms", "p999_ms", "max_ms"})
    for (const char* stage : {"preprocess", "network", "decode", "total"}) {
      ASSERT_TRUE(j[table].contains(stage)) << table << "." << stage;
      EXPECT_GT(j[table][stage].get<double>(), 0.0) << table << "." << stage;
    }
  for (const char* stage : {"preprocess", "network", "decode", "total"}) {
    EXPECT_LE(j["median_ms"][stage].get<double>(), j["p99_ms"][stage].get<double>()) << stage;
    EXPECT_LE(j["p99_ms"][stage].get<double>(), j["p999_ms"][stage].get<double>()) << stage;
    EXPECT_LE(j["p999_ms"][stage].get<double>(), j["max_ms"][stage].get<double>()) << stage;
  }
  // With 3 frames the nearest-rank p99 and p99.9 are the slowest frame.
  EXPECT_EQ(j["p99_ms"]["total"].get<double>(), j["max_ms"]["total"].get<double>());
  // The tail report: p99 over the median, and shares (0..1) of frames with page faults, preemptions, sleeps.
  const nlohmann::json& tail = j["tail"];
  EXPECT_NEAR(tail["p99_over_median"].get<double>(),
              j["p99_ms"]["total"].get<double>() / j["median_ms"]["total"].get<double>(), 1e-9);
  for (const char* key : {"share_with_page_faults", "share_preempted", "share_with_sleeps"})
    for (const char* part : {"all", "tail"}) {
      EXPECT_GE(tail[key][part].get<double>(), 0.0) << key;
      EXPECT_LE(tail[key][part].get<double>(), 1.0) << key;
    }
  for (const char* key : {"page_faults", "voluntary_switches", "involuntary_switches"})
    EXPECT_GE(tail[key].get<long>(), 0) << key;
  // Every frame's total is the sum of its stages, so the median total is at least the median network time.
  EXPECT_GE(j["median_ms"]["total"].get<double>(), j["median_ms"]["network"].get<double>());
  // GMAC/s counts what the int8 executor runs: the C = 16 network as specified (2.87 GMAC) with conv6 and
  // the 2×2 heads replaced by their 10×10 composition (224² · 4 · 16 · 100); model_gmac_per_s keeps the
  // peers' convention. conv6 (transposed 9×9, padding 4, 225 → 225) counts the taps that land inside: 2005
  // per row and column (225 · 9 minus 4 + 3 + 2 + 1 at each end).
  const double network_s = j["median_ms"]["network"].get<double>() * 1e-3;
  const double model = j["model_gmac_per_s"].get<double>() * network_s;
  EXPECT_NEAR(model, 2.87, 0.01);
  const double executed = model - 2005.0 * 2005 * 16 * 16 * 1e-9 - 224.0 * 224 * 4 * 16 * 4 * 1e-9 +
                          224.0 * 224 * 4 * 16 * 100 * 1e-9;
  EXPECT_NEAR(j["gmac_per_frame"].get<double>(), executed, 1e-3);
  EXPECT_NEAR(j["model_gmac_per_frame"].get<double>(), 2.87, 0.01);
  // The rate is the executed MACs over the median network time (not the model's count, not the total time).
  EXPECT_NEAR(j["gmac_per_s"].get<double>() / (executed / network_s), 1.0, 1e-6);
  // A peak is measured whenever this machine has a peak loop, and the % of peak is taken against it.
  const double peak = j["peak_gmac_per_s"].get<double>();
  if (j["peak_loop"].get<std::string>() == "none") {
    EXPECT_EQ(peak, 0.0);
  } else {
    EXPECT_GT(peak, 0.0) << j["peak_loop"];
    EXPECT_NEAR(j["pct_of_peak"].get<double>(), 100.0 * j["gmac_per_s"].get<double>() / peak, 1e-6);
  }
}

TEST(GrconvBench, BadUsageFailsWithoutWritingAReport) {
  if (!fs::exists(GRCONV_BIN_DIR "/grconv")) GTEST_SKIP() << "grconv is not built";
  testing::TempDir dir;
  const std::string out = dir / "bench.json";
  EXPECT_NE(run_grconv("bench --channels 16 --model " + (dir / "none.grcv") + " --frames 1 --json " + out), 0);
  EXPECT_NE(run_grconv("bench --channels 16 --isa no_such_isa --frames 1 --json " + out), 0);
  EXPECT_NE(run_grconv("bench --model " + (dir / "missing.grcv") + " --frames 1 --json " + out), 0);
  EXPECT_FALSE(fs::exists(out));
}

// scripts/bench.sh takes its ISA list from here: exactly the ISAs this build and CPU run, scalar first.
TEST(GrconvBench, ListIsasNamesWhatThisMachineRuns) {
  if (!fs::exists(GRCONV_BIN_DIR "/grconv")) GTEST_SKIP() << "grconv is not built";
  testing::TempDir dir;
  const std::string out = dir / "isas.txt";
  ASSERT_EQ(std::system((std::string(GRCONV_BIN_DIR "/grconv bench --list-isas >") + out).c_str()), 0);
  std::ifstream in(out);
  std::vector<std::string> listed;
  for (std::string line; std::getline(in, line);) listed.push_back(line);
  std::vector<std::string> expected;
  for (kernels::Isa isa : kernels::available_isas()) expected.push_back(kernels::isa_name(isa));
  EXPECT_EQ(listed, expected);
  ASSERT_FALSE(listed.empty());
  EXPECT_EQ(listed.front(), "scalar");
}

// The edge package's grconv-bench is the same command: the same ISA list and the same report keys.
TEST(GrconvBench, EdgePackageProgramIsTheSameCommand) {
  if (!fs::exists(GRCONV_BIN_DIR "/grconv-bench")) GTEST_SKIP() << "grconv-bench is not built";
  testing::TempDir dir;
  const std::string isas = dir / "isas.txt", cli_isas = dir / "cli_isas.txt", out = dir / "bench.json";
  ASSERT_EQ(std::system((std::string(GRCONV_BIN_DIR "/grconv-bench --list-isas >") + isas).c_str()), 0);
  ASSERT_EQ(std::system((std::string(GRCONV_BIN_DIR "/grconv bench --list-isas >") + cli_isas).c_str()), 0);
  std::ifstream a(isas), b(cli_isas);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));
  ASSERT_EQ(std::system((std::string(GRCONV_BIN_DIR "/grconv-bench --channels 8 --frames 2 --warmup 0 --json ") + out +
                         " > /dev/null")
                            .c_str()),
            0);
  const nlohmann::json j = read_json(out);
  EXPECT_EQ(j["channels"], 8);
  EXPECT_EQ(j["frames"], 2);
  EXPECT_TRUE(j.contains("tail"));
  EXPECT_NE(std::system((std::string(GRCONV_BIN_DIR "/grconv-bench --channels 0 > /dev/null 2>&1")).c_str()), 0);
}

// --realtime as the edge node uses it: the report names the scheduling the frames ran under, and a process
// without the permission is refused with the way to grant it (setpriv/prlimit take it away here).
TEST(GrconvBench, RealtimeRunsOnSchedFifoOrSaysHowToGrantIt) {
  if (!fs::exists(GRCONV_BIN_DIR "/grconv-bench")) GTEST_SKIP() << "grconv-bench is not built";
  testing::TempDir dir;
  const std::string out = dir / "bench.json", err = dir / "err.txt";
  const std::string bench = GRCONV_BIN_DIR "/grconv-bench --channels 8 --frames 2 --warmup 0 --threads 2";
  ASSERT_EQ(std::system((bench + " --json " + out + " > /dev/null").c_str()), 0);
  EXPECT_EQ(read_json(out)["scheduling"], "SCHED_OTHER");
  const std::string unprivileged =
      std::string(geteuid() == 0 ? "setpriv --bounding-set=-sys_nice,-ipc_lock --inh-caps=-sys_nice,-ipc_lock " : "") +
      "prlimit --rtprio=0 --memlock=0 ";
  EXPECT_NE(std::system((unprivileged + bench + " --realtime 10 > /dev/null 2> " + err).c_str()), 0);
  std::ifstream e(err);
  const std::string message((std::istreambuf_iterator<char>(e)), {});
  EXPECT_NE(message.find("--realtime"), std::string::npos) << message;
  // Memory is locked first, so its refusal comes first; under ASan mlockall is a no-op that succeeds, and the
  // SCHED_FIFO refusal is the one seen.
  EXPECT_NE(message.find(testing::kAddressSanitizer ? "LimitRTPRIO" : "LimitMEMLOCK"), std::string::npos) << message;
  if (std::system((bench + " --realtime 10 --json " + out + " > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "this machine refuses SCHED_FIFO to the test (not root, no CAP_SYS_NICE)";
  EXPECT_EQ(read_json(out)["scheduling"], "SCHED_FIFO 10, memory locked");
}

}  // namespace
}  // namespace grconv
