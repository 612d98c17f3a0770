// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "tofpilot/host/error.hpp"

namespace tofpilot::sim {

/// An impossible simulator configuration; what() starts with the field ("tof.rate_hz: ...",
/// "drone.body_radius_m: ...", "drones: ...").
class ConfigError : public Error {
 public:
  using Error::Error;
};

}  // namespace tofpilot::sim
