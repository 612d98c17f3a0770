// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/paper_controller.hpp"

namespace tofpilot::sim {
namespace {

avoid::AvoidServiceConfig service_config(const PaperControllerConfig& c) {
  avoid::AvoidServiceConfig s;
  s.params = c.params;
  s.steering = c.steering;
  s.flight_time_s = c.flight_time_s;
  s.swarm.enabled = c.swarm_guard;
  s.policy = c.policy;
  s.auto_takeoff = true;  // the paper's app takes off by itself
  return s;
}

}  // namespace

PaperController::PaperController(const PaperControllerConfig& config)
    : service_(service_config(config)) {}

void PaperController::exchange(std::uint64_t /*now_ns*/, std::span<const DroneUplink> uplinks,
                               std::vector<idl::Command>* commands) {
  for (const DroneUplink& up : uplinks) {
    out_.clear();
    if (up.state) service_.on_state(*up.state, &out_);
    if (up.depth) service_.on_depth(*up.depth, &out_);
    commands->insert(commands->end(), out_.commands.begin(), out_.commands.end());
  }
}

}  // namespace tofpilot::sim
