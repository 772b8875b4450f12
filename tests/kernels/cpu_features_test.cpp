// CPU feature probing and ISA selection.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "kernels/cpu/cpu_features.hpp"

namespace grconv::kernels {
namespace {

// Restores an environment variable on scope exit.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    if (value) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_) setenv(name_, old_.c_str(), 1);
    else unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(CpuFeatures, NamesRoundTrip) {
  for (Isa isa : kAllIsas) {
    auto parsed = parse_isa(isa_name(isa));
    ASSERT_TRUE(parsed.has_value()) << isa_name(isa);
    EXPECT_EQ(*parsed, isa);
  }
  EXPECT_FALSE(parse_isa("auto").has_value());
  EXPECT_FALSE(parse_isa("avx512").has_value());
  EXPECT_FALSE(parse_isa("").has_value());
}

TEST(CpuFeatures, ImpliedFeaturesAreConsistent) {
  const CpuFeatures& f = cpu_features();
  EXPECT_TRUE(!f.avx2 || f.avx);
  EXPECT_TRUE(!f.fma || f.avx);
  EXPECT_TRUE(!(f.avx512vnni || f.avx512bw || f.avx512vl || f.avx512dq) || f.avx512f);
  EXPECT_TRUE(!f.avxvnni || f.avx2);
  EXPECT_TRUE(!f.dotprod || f.neon);
  EXPECT_FALSE(describe_cpu_features().empty());
}

#if defined(__x86_64__) && defined(__linux__)
// cpuid must agree with what the kernel reports in /proc/cpuinfo (which also accounts for XSAVE state).
TEST(CpuFeatures, AgreesWithProcCpuinfo) {
  std::ifstream in("/proc/cpuinfo");
  if (!in) GTEST_SKIP() << "/proc/cpuinfo is not readable";
  std::string line;
  std::set<std::string> flags;
  while (std::getline(in, line))
    if (line.rfind("flags", 0) == 0) {
      std::istringstream words(line.substr(line.find(':') + 1));
      for (std::string w; words >> w;) flags.insert(w);
      break;
    }
  if (flags.empty()) GTEST_SKIP() << "no flags line in /proc/cpuinfo";
  auto has = [&flags](const char* name) { return flags.count(name) == 1; };
  const CpuFeatures& f = cpu_features();
  EXPECT_EQ(f.avx2, has("avx2"));
  EXPECT_EQ(f.fma, has("fma"));
  EXPECT_EQ(f.avx512f, has("avx512f"));
  EXPECT_EQ(f.avx512bw, has("avx512bw"));
  EXPECT_EQ(f.avx512vl, has("avx512vl"));
  EXPECT_EQ(f.avx512vnni, has("avx512_vnni"));
  EXPECT_EQ(f.avxvnni, has("avx_vnni"));
}
#endif

TEST(CpuFeatures, AvailableIsasAreBuiltAndSupported) {
  const auto available = available_isas();
  ASSERT_FALSE(available.empty());
  EXPECT_EQ(available.front(), Isa::scalar);
  for (Isa isa : available) {
    EXPECT_TRUE(isa_built(isa)) << isa_name(isa);
    EXPECT_TRUE(isa_supported_by_cpu(isa)) << isa_name(isa);
  }
  EXPECT_EQ(best_available_isa(), available.back());
  for (Isa isa : built_isas()) EXPECT_TRUE(isa_built(isa));
  EXPECT_FALSE(isa_built(Isa::neon_dotprod) && isa_built(Isa::avx2)) << "one architecture per binary";
}

TEST(CpuFeatures, ResolveAutoPicksTheBestUnlessTheEnvironmentSaysOtherwise) {
  {
    ScopedEnv env(kIsaEnvVar, nullptr);
    EXPECT_EQ(resolve_isa("auto"), best_available_isa());
    EXPECT_EQ(resolve_isa(""), best_available_isa());
  }
  {
    ScopedEnv env(kIsaEnvVar, "scalar");
    EXPECT_EQ(resolve_isa("auto"), Isa::scalar);
    // An explicit request wins over the environment.
    EXPECT_EQ(resolve_isa(isa_name(best_available_isa())), best_available_isa());
  }
  {
    ScopedEnv env(kIsaEnvVar, "bogus");
    try {
      resolve_isa("auto");
      FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("GRCONV_ISA"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos) << e.what();
    }
  }
}

TEST(CpuFeatures, ResolveRejectsUnknownUnbuiltAndUnsupported) {
  EXPECT_THROW(resolve_isa("sse9"), std::invalid_argument);
  for (Isa isa : kAllIsas) {
    if (isa_built(isa) && isa_supported_by_cpu(isa)) {
      EXPECT_EQ(resolve_isa(isa_name(isa)), isa);
    } else {
      try {
        resolve_isa(isa_name(isa));
        ADD_FAILURE() << isa_name(isa) << " resolved although it is not available";
      } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_TRUE(what.find("not built") != std::string::npos || what.find("not supported") != std::string::npos)
            << what;
      }
    }
  }
}

}  // namespace
}  // namespace grconv::kernels
