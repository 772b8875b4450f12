// The Cyclone XML that docs/ros2.md gives for a robot network and for a cell of cameras is accepted by Cyclone:
// each block, moved onto loopback (interface lo, peers 127.0.0.1) so the test sends nothing elsewhere, starts a
// real participant in grconv-echo, which then waits for samples (exit 2 on its timeout) instead of failing on
// the configuration (exit 1).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>

#include "edge/edge_test_support.hpp"

namespace grconv::testing {
namespace {

std::vector<std::string> xml_blocks(const std::string& markdown) {
  static const std::regex block("```xml\\n([\\s\\S]*?)```");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(markdown.begin(), markdown.end(), block); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

TEST(Ros2Docs, CycloneAcceptsTheRobotNetworkAndCellConfigurations) {
  dds_env();
  const std::string doc = ChildProcess::slurp(std::string(GRCONV_SOURCE_DIR) + "/docs/ros2.md");
  const std::vector<std::string> blocks = xml_blocks(doc);
  ASSERT_EQ(blocks.size(), 2u) << "docs/ros2.md: the robot network and the cell of N cameras";
  TempDir dir;
  const std::string saved = std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "";
  for (size_t i = 0; i < blocks.size(); ++i) {
    std::string xml = std::regex_replace(blocks[i], std::regex("name=\"eth0\""), "name=\"lo\"");
    xml = std::regex_replace(xml, std::regex(R"(\b\d+\.\d+\.\d+\.\d+\b)"), "127.0.0.1");
    ASSERT_EQ(xml.find("eth0"), std::string::npos);
    const std::string path = dir / ("config" + std::to_string(i) + ".xml");
    std::ofstream(path) << xml;
    ::setenv("CYCLONEDDS_URI", ("file://" + path).c_str(), 1);
    std::string output;
    const int code = run_program({program("grconv-echo"), "/grconv/grasps", "--count", "1", "--timeout", "1"},
                                 dir.str(), &output);
    ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);
    EXPECT_EQ(code, 2) << "block " << i << ":\n" << xml << "\n" << output;
    EXPECT_NE(output.find("timed out"), std::string::npos) << output;
    EXPECT_EQ(output.find("config:"), std::string::npos) << "Cyclone complained:\n" << output;
  }
}

TEST(Ros2Docs, AConfigurationCycloneRefusesFailsTheSameCheck) {
  // The check above can fail: an unknown element makes grconv-echo exit 1 with Cyclone's complaint.
  dds_env();
  TempDir dir;
  const std::string path = dir / "bad.xml";
  std::ofstream(path) << R"(<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General>)"
                      << R"(<NoSuchElement>1</NoSuchElement></General></Domain></CycloneDDS>)";
  const std::string saved = std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "";
  ::setenv("CYCLONEDDS_URI", ("file://" + path).c_str(), 1);
  std::string output;
  const int code = run_program({program("grconv-echo"), "/grconv/grasps", "--count", "1", "--timeout", "1"}, dir.str(),
                               &output);
  ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);
  EXPECT_EQ(code, 1) << output;
  EXPECT_NE(output.find("NoSuchElement"), std::string::npos) << output;
}

}  // namespace
}  // namespace grconv::testing
