// SPDX-License-Identifier: Apache-2.0
// The DDS options every `tofpilot` participant command takes (--dds, --domain, --network), in
// one place so that they read and behave the same everywhere. For CLI code only: needs CLI11.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "tofpilot/dds/participant.hpp"

namespace tofpilot::dds {

struct DdsCliOptions {
  std::string vendor = "fastdds";
  std::uint32_t domain = 0;
  std::string network = "localhost";

  [[nodiscard]] ParticipantConfig participant_config(std::string name) const {
    ParticipantConfig c;
    c.vendor = parse_vendor(vendor).value_or(Vendor::kFastDds);  // checked by the option
    c.domain_id = domain;
    c.scope = network == "lan" ? NetworkScope::kLan : NetworkScope::kLocalhost;
    c.name = std::move(name);
    return c;
  }
  /// "fastdds domain 0 (localhost)", for start-up lines and errors.
  [[nodiscard]] std::string describe() const {
    return vendor + " domain " + std::to_string(domain) + " (" + network + ")";
  }
};

inline void add_dds_options(CLI::App* cmd, DdsCliOptions* o) {
  cmd->add_option("--dds", o->vendor, "DDS vendor")
      ->check(CLI::IsMember({"fastdds", "cyclone"}))
      ->capture_default_str();
  cmd->add_option("--domain", o->domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--network", o->network,
                  "localhost: unicast on 127.0.0.1 only (default); lan: the vendor's ordinary "
                  "discovery, or its profile file (FASTRTPS_DEFAULT_PROFILES_FILE / "
                  "CYCLONEDDS_URI)")
      ->check(CLI::IsMember({"localhost", "lan"}))
      ->capture_default_str();
}

}  // namespace tofpilot::dds
