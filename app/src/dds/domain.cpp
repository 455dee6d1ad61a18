#include "pointguard/app/dds/domain.h"

#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace pointguard::app::dds {

DomainConfig ResolveDomainConfig(std::string_view flag, const char* environment_uri) {
  if (!flag.empty()) {
    std::string config(flag);
    const bool is_xml = config.front() == '<';
    const bool has_scheme = config.find("://") != std::string::npos;
    if (!is_xml && !has_scheme) {
      if (!std::filesystem::is_regular_file(config)) {
        throw std::runtime_error("--dds-config: " + config +
                                 " is neither a file, a file:// URI nor XML");
      }
      config = "file://" + std::filesystem::absolute(config).string();
    }
    return {ConfigSource::kFlag, config};
  }
  if (environment_uri != nullptr && environment_uri[0] != '\0') {
    return {ConfigSource::kEnvironment, environment_uri};
  }
  return {ConfigSource::kShippedLoopback, kLoopbackConfigXml};
}

DomainConfig ResolveDomainConfig(std::string_view flag) {
  return ResolveDomainConfig(flag, std::getenv("CYCLONEDDS_URI"));
}

std::string Describe(const DomainConfig& config) {
  switch (config.source) {
    case ConfigSource::kShippedLoopback:
      return "the shipped loopback configuration (lo, no multicast, peer 127.0.0.1)";
    case ConfigSource::kEnvironment:
      return "CYCLONEDDS_URI=" + config.config;
    case ConfigSource::kFlag:
      return "--dds-config " + config.config;
  }
  return "?";
}

std::uint32_t DomainIdFromEnvironment() {
  const char* value = std::getenv("ROS_DOMAIN_ID");
  if (value == nullptr || value[0] == '\0') return 0;
  const std::string_view text(value);
  std::uint32_t id = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (error != std::errc() || end != text.data() + text.size() || id > 232) {
    throw std::runtime_error("ROS_DOMAIN_ID: '" + std::string(text) +
                             "' is not a domain id in [0, 232]");
  }
  return id;
}

Participant::Participant(std::uint32_t domain_id, const DomainConfig& config)
    : domain_id_(domain_id), config_(config) {
  domain_ = dds_create_domain(domain_id, config_.config.c_str());
  if (domain_ < 0) {
    throw std::runtime_error("DDS domain " + std::to_string(domain_id) + " with " +
                             Describe(config_) + ": " + dds_strretcode(domain_) +
                             (domain_ == DDS_RETCODE_PRECONDITION_NOT_MET
                                  ? " (this process already created that domain)"
                                  : ""));
  }
  participant_ = dds_create_participant(domain_id, nullptr, nullptr);
  if (participant_ < 0) {
    const dds_return_t error = participant_;
    dds_delete(domain_);
    throw std::runtime_error("DDS participant on domain " + std::to_string(domain_id) + ": " +
                             dds_strretcode(error));
  }
}

Participant::~Participant() {
  // Deleting the domain deletes the participant and everything made on it.
  dds_delete(domain_);
}

}  // namespace pointguard::app::dds
