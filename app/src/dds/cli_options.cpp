#include "pointguard/app/dds/cli_options.h"

namespace pointguard::app::dds {

std::uint32_t DdsCliOptions::DomainId() const {
  return domain >= 0 ? static_cast<std::uint32_t>(domain) : DomainIdFromEnvironment();
}

DomainConfig DdsCliOptions::Config() const { return ResolveDomainConfig(dds_config); }

void AddDdsOptions(CLI::App& cmd, DdsCliOptions& options) {
  cmd.add_option("--domain", options.domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  cmd.add_option("--dds-config", options.dds_config,
                 "Cyclone DDS configuration (file, file:// URI or XML) instead of "
                 "CYCLONEDDS_URI or the shipped loopback-only one (lo, no multicast)");
}

}  // namespace pointguard::app::dds
