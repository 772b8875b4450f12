// The bundled Cyclone DDS configuration keeps every test and demo on loopback: no multicast, interface lo
// only, discovery peers on 127.0.0.1 — and it is a configuration Cyclone accepts and discovers with.
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <string>

#include "drivers/dds/dds.hpp"
#include "edge_test_support.hpp"
#include "model/base/error.hpp"
#include "model/base/paths.hpp"

namespace grconv::testing {
namespace {

std::string without_comments(std::string xml) {
  for (size_t a; (a = xml.find("<!--")) != std::string::npos;) {
    const size_t b = xml.find("-->", a);
    xml.erase(a, b == std::string::npos ? std::string::npos : b + 3 - a);
  }
  return xml;
}

std::vector<std::string> attribute_values(const std::string& xml, const std::string& element, const std::string& attr) {
  std::vector<std::string> values;
  const std::regex tag("<" + element + "\\b([^>]*)>");
  const std::regex value("\\b" + attr + "\\s*=\\s*\"([^\"]*)\"");
  for (std::sregex_iterator it(xml.begin(), xml.end(), tag), end; it != end; ++it) {
    const std::string attrs = (*it)[1];
    std::smatch m;
    values.push_back(std::regex_search(attrs, m, value) ? m[1].str() : "");
  }
  return values;
}

TEST(DdsConfig, LoopbackXmlIsLoopbackOnly) {
  const std::string xml = without_comments(ChildProcess::slurp(loopback_config_path()));
  ASSERT_FALSE(xml.empty()) << loopback_config_path();

  EXPECT_TRUE(std::regex_search(xml, std::regex("<AllowMulticast>\\s*false\\s*</AllowMulticast>")))
      << "multicast must be off";
  // Nothing else that names a multicast address or turns on interface auto-detection.
  EXPECT_EQ(std::regex_search(xml, std::regex("Multicast[A-Za-z]*Address")), false);
  EXPECT_EQ(xml.find("autodetermine=\"true\""), std::string::npos);

  const auto interfaces = attribute_values(xml, "NetworkInterface", "name");
  ASSERT_FALSE(interfaces.empty()) << "an explicit interface is required";
  for (const auto& name : interfaces) EXPECT_EQ(name, "lo");
  EXPECT_EQ(xml.find("<NetworkInterfaceAddress>"), std::string::npos)
      << "use <Interfaces><NetworkInterface name=\"lo\"/>";

  const auto peers = attribute_values(xml, "Peer", "address");
  ASSERT_FALSE(peers.empty()) << "with multicast off, discovery needs explicit peers";
  for (const auto& peer : peers) EXPECT_TRUE(peer == "127.0.0.1" || peer == "localhost") << peer;

  // Every IPv4 address anywhere in the file is a loopback one.
  const std::regex ipv4("\\b(\\d{1,3})\\.\\d{1,3}\\.\\d{1,3}\\.\\d{1,3}\\b");
  for (std::sregex_iterator it(xml.begin(), xml.end(), ipv4), end; it != end; ++it) EXPECT_EQ((*it)[1].str(), "127");

  EXPECT_TRUE(std::regex_search(xml, std::regex("<ParticipantIndex>\\s*auto\\s*</ParticipantIndex>")));
}

TEST(DdsConfig, CycloneAcceptsTheBundledConfiguration) {
  dds_env();
  const dds::Participant participant;  // throws if Cyclone rejects the file
  EXPECT_GT(participant.get(), 0);
  EXPECT_EQ(participant.domain(), dds_env().domain());
}

TEST(DdsConfig, ProgramsDefaultToTheBundledConfiguration) {
  dds_env();
  const std::string saved = std::getenv("CYCLONEDDS_URI");
  ::unsetenv("CYCLONEDDS_URI");
  const std::string uri = dds::ensure_dds_config();
  EXPECT_EQ(uri, "file://" + loopback_dds_config());
  EXPECT_TRUE(std::filesystem::exists(loopback_dds_config()));
  // A configuration the user chose is left alone.
  ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);
  EXPECT_EQ(dds::ensure_dds_config(), saved);
}

TEST(DdsConfig, BadConfigurationIsAClearError) {
  dds_env();
  TempDir dir;
  const std::string bad = dir / "bad.xml";
  std::ofstream(bad) << "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General></Domain></CycloneDDS>";
  const std::string saved = std::getenv("CYCLONEDDS_URI");
  ::setenv("CYCLONEDDS_URI", ("file://" + bad).c_str(), 1);
  // A fresh domain id: Cyclone reads the configuration when a process first creates that domain.
  const uint32_t domain = dds_env().domain() == 232 ? 231 : 232;
  try {
    dds::Participant p(domain);
    ADD_FAILURE() << "a configuration with an unknown element was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CYCLONEDDS_URI"), std::string::npos) << e.what();
  }
  ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);
}

TEST(DdsConfig, DomainFromEnvironmentIsValidated) {
  dds_env();
  const std::string saved = std::getenv("GRCONV_DDS_DOMAIN");
  ::setenv("GRCONV_DDS_DOMAIN", "7", 1);
  EXPECT_EQ(dds::default_domain(), 7u);
  ::setenv("GRCONV_DDS_DOMAIN", "999", 1);
  EXPECT_THROW(dds::default_domain(), Error);
  ::setenv("GRCONV_DDS_DOMAIN", "seven", 1);
  EXPECT_THROW(dds::default_domain(), Error);
  ::setenv("GRCONV_DDS_DOMAIN", saved.c_str(), 1);
}

}  // namespace
}  // namespace grconv::testing
