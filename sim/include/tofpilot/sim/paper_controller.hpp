// SPDX-License-Identifier: Apache-2.0
// The paper's on-board app as a Controller: take off, then one AvoidanceCore per drone turning
// each depth frame into a hover setpoint, with the app's supervisor (battery low or flight
// timer -> land). It is the same AvoidService that `tofpilot avoid` runs behind DDS, so a flight
// in-process and one over DDS decide alike.
#pragma once

#include <cstdint>

#include "tofpilot/avoid/avoid_service.hpp"
#include "tofpilot/idl/messages.hpp"
#include "tofpilot/onboard/params.hpp"
#include "tofpilot/sim/controller.hpp"

namespace tofpilot::sim {

struct PaperControllerConfig {
  onboard::AvoidanceParams params{};  ///< max_vx_mps = vmax, default_height_m = cruise height
  bool steering = true;               ///< false: yaw rate forced to 0 (braking tests)
  /// Flight timer from the first processed frame (the app's ToFly); 0 = none.
  double flight_time_s = 0.0;
  bool swarm_guard = true;  ///< keep drones apart (AvoidServiceConfig::swarm)
  avoid::Policy policy = avoid::Policy::kPaper;
};

class PaperController final : public Controller {
 public:
  explicit PaperController(const PaperControllerConfig& config);
  void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                std::vector<idl::Command>* commands) override;

  using DroneStats = avoid::AvoidService::DroneStats;
  /// Per-drone decision statistics (frames seen per branch); nullptr for an unknown drone.
  [[nodiscard]] const DroneStats* stats(std::uint16_t drone_id) const noexcept {
    return service_.stats(drone_id);
  }

 private:
  avoid::AvoidService service_;
  avoid::AvoidOutput out_;
};

}  // namespace tofpilot::sim
