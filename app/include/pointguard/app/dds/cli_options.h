#pragma once
// The DDS options every pointguard process that joins the bridge offers (monitor,
// control-node, perception-node): the same names, defaults and help text everywhere.
//
//   DdsCliOptions dds;
//   AddDdsOptions(cmd, dds);                    // --domain, --dds-config
//   ...
//   Participant participant(dds.DomainId(), dds.Config());  // after parsing
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "pointguard/app/dds/domain.h"

namespace pointguard::app::dds {

struct DdsCliOptions {
  int domain = -1;          // --domain; < 0: ROS_DOMAIN_ID, else 0
  std::string dds_config;   // --dds-config; empty: CYCLONEDDS_URI, else the shipped loopback

  // The resolved domain id and configuration; throw std::runtime_error as
  // DomainIdFromEnvironment and ResolveDomainConfig do.
  std::uint32_t DomainId() const;
  DomainConfig Config() const;
};

// Adds --domain (checked to [0, 232]) and --dds-config to `cmd`, bound to `options`, which
// must outlive the parse.
void AddDdsOptions(CLI::App& cmd, DdsCliOptions& options);

}  // namespace pointguard::app::dds
