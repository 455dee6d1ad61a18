// The DDS network configuration: loopback unless the user explicitly chooses otherwise,
// checked both in the shipped XML and in what Cyclone DDS actually applies.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "dds_test_support.h"
#include "pointguard/app/dds/domain.h"

namespace pointguard::app::dds {
namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const std::filesystem::path kShippedXml =
    std::filesystem::path(POINTGUARD_SOURCE_DIR) / "app/dds/cyclonedds-loopback.xml";

TEST(DdsConfig, CompiledInConfigurationIsTheShippedFile) {
  ASSERT_TRUE(std::filesystem::exists(kShippedXml)) << kShippedXml;
  EXPECT_EQ(std::string(kLoopbackConfigXml), ReadFile(kShippedXml))
      << "the binary's default must be app/dds/cyclonedds-loopback.xml, verbatim";
}

TEST(DdsConfig, WithoutFlagOrEnvironmentTheShippedLoopbackConfigurationIsUsed) {
  for (const char* unset : {static_cast<const char*>(nullptr), ""}) {
    const DomainConfig config = ResolveDomainConfig("", unset);
    EXPECT_EQ(config.source, ConfigSource::kShippedLoopback);
    EXPECT_EQ(config.config, kLoopbackConfigXml);
  }
}

TEST(DdsConfig, EnvironmentThenFlagOverrideTheDefault) {
  const DomainConfig from_env = ResolveDomainConfig("", "file:///etc/cyclone.xml");
  EXPECT_EQ(from_env.source, ConfigSource::kEnvironment);
  EXPECT_EQ(from_env.config, "file:///etc/cyclone.xml");
  const DomainConfig from_flag = ResolveDomainConfig(kShippedXml.string(), "file:///etc/cyclone.xml");
  EXPECT_EQ(from_flag.source, ConfigSource::kFlag);
  EXPECT_EQ(from_flag.config, "file://" + kShippedXml.string()) << "a plain path becomes a URI";
  EXPECT_EQ(ResolveDomainConfig("<CycloneDDS/>", nullptr).config, "<CycloneDDS/>");
  EXPECT_THROW(ResolveDomainConfig("/no/such/cyclonedds.xml", nullptr), std::runtime_error);
}

TEST(DdsConfig, ResolveReadsCycloneddsUriFromTheEnvironment) {
  // ctest points CYCLONEDDS_URI at the shipped file; outside ctest it may be unset.
  const char* uri = std::getenv("CYCLONEDDS_URI");
  const DomainConfig config = ResolveDomainConfig("");
  if (uri == nullptr || uri[0] == '\0') {
    EXPECT_EQ(config.source, ConfigSource::kShippedLoopback);
  } else {
    EXPECT_EQ(config.source, ConfigSource::kEnvironment);
    EXPECT_EQ(config.config, uri);
  }
}

TEST(DdsConfig, RosDomainIdIsReadAndChecked) {
  const char* saved = std::getenv("ROS_DOMAIN_ID");
  const std::string restore = saved == nullptr ? "" : saved;
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(DomainIdFromEnvironment(), 0u);
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(DomainIdFromEnvironment(), 42u);
  for (const char* bad : {"-1", "233", "4x", "x"}) {
    setenv("ROS_DOMAIN_ID", bad, 1);
    EXPECT_THROW(DomainIdFromEnvironment(), std::runtime_error) << bad;
  }
  if (saved == nullptr) {
    unsetenv("ROS_DOMAIN_ID");
  } else {
    setenv("ROS_DOMAIN_ID", restore.c_str(), 1);
  }
}

// What Cyclone DDS applies, read back from its own configuration trace.
TEST(DdsConfig, EffectiveConfigurationIsLoopbackOnly) {
  const std::filesystem::path trace =
      std::filesystem::temp_directory_path() /
      ("pointguard-dds-config-" + std::to_string(getpid()) + ".log");
  DomainConfig config = testing::LoopbackConfig();
  config.config += ",<Tracing><Category>config</Category><OutputFile>" + trace.string() +
                   "</OutputFile></Tracing>";
  { Participant participant(testing::ClaimTestDomainId(), config); }
  const std::string log = ReadFile(trace);
  std::filesystem::remove(trace);
  ASSERT_FALSE(log.empty()) << "no Cyclone trace in " << trace;

  auto value = [&](const std::string& key) {
    const std::regex line("config: Domain/" + key + ": ([^ \\n]*)");
    std::smatch match;
    return std::regex_search(log, match, line) ? match[1].str() : std::string("<absent>");
  };
  EXPECT_EQ(value("General/Interfaces/NetworkInterface\\[@name\\]"), "lo");
  EXPECT_EQ(value("General/AllowMulticast/#text"), "false");
  EXPECT_EQ(value("Discovery/ParticipantIndex/#text"), "auto");
  EXPECT_GE(std::stoi(value("Discovery/MaxAutoParticipantIndex/#text")), 32);
  EXPECT_EQ(value("Discovery/Peers/Peer\\[@Address\\]"), "127.0.0.1");

  std::smatch selected;
  ASSERT_TRUE(std::regex_search(log, selected, std::regex("selected interfaces: ([^\\n]*)")));
  EXPECT_TRUE(std::regex_match(selected[1].str(), std::regex("lo \\([^)]*\\)")))
      << "only lo may be selected, got: " << selected[1];

  // Every address discovery sends to is on 127.0.0.1.
  std::smatch peers;
  ASSERT_TRUE(std::regex_search(log, peers, std::regex("add_peer_addresses: add ([^\\n]*)")));
  const std::string list = peers[1].str();
  const std::regex address("udp/([0-9.]+):");
  int addresses = 0;
  for (auto it = std::sregex_iterator(list.begin(), list.end(), address);
       it != std::sregex_iterator(); ++it, ++addresses) {
    EXPECT_EQ((*it)[1].str(), "127.0.0.1");
  }
  EXPECT_GE(addresses, 1);
}

TEST(DdsConfig, ASecondParticipantOnTheSameDomainInOneProcessIsAnError) {
  Participant first(testing::ClaimTestDomainId(), testing::LoopbackConfig());
  EXPECT_THROW(Participant(first.domain_id(), testing::LoopbackConfig()), std::runtime_error);
}

}  // namespace
}  // namespace pointguard::app::dds
