// The namespace options of the programs refuse what ROS 2 would refuse, in one line and a non-zero exit, before
// anything starts.
#include <gtest/gtest.h>

#include "edge/edge_test_support.hpp"

namespace grconv::testing {
namespace {

TEST(NamespaceOptions, InvalidNamespacesAndMisplacedOptionsAreRefused) {
  dds_env();
  TempDir dir;
  std::string out;
  EXPECT_EQ(run_program({program("grconv-edge"), "--source", "synthetic", "--namespace", "1cam"}, dir.str(), &out), 1);
  EXPECT_NE(out.find("grconv-edge: error: namespace '1cam': a token must not start with a digit"), std::string::npos)
      << out;
  EXPECT_EQ(run_program({program("grconv-controller"), "--camera", "cam-1", "--timeout", "1"}, dir.str(), &out), 1);
  EXPECT_NE(out.find("namespace 'cam-1'"), std::string::npos) << out;
  EXPECT_EQ(run_program({program("grconv-controller"), "--robot-namespace", "armA", "--joint-sink", "can:sim",
                         "--timeout", "1"},
                        dir.str(), &out),
            1);
  EXPECT_NE(out.find("--robot-namespace applies to --joint-sink dds only"), std::string::npos) << out;
  EXPECT_EQ(run_program({program("grconv-sim-baxter"), "--namespace", "arm//A", "--duration", "1"}, dir.str(), &out),
            1);
  EXPECT_NE(out.find("empty token"), std::string::npos) << out;
  EXPECT_EQ(run_program({program("grconv-sim-baxter"), "--ros1", "--namespace", "armA"}, dir.str(), &out), 1);
  EXPECT_NE(out.find("--namespace is for the DDS topics"), std::string::npos) << out;
}

}  // namespace
}  // namespace grconv::testing
