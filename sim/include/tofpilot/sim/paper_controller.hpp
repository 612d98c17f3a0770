// SPDX-License-Identifier: Apache-2.0
// The paper's on-board app as a Controller: take off, then one AvoidanceCore per drone turning
// each depth frame into a hover setpoint, with the app's supervisor (battery low or flight
// timer -> land).
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/supervisor.hpp"
#include "tofpilot/sim/controller.hpp"

namespace tofpilot::sim {

struct PaperControllerConfig {
  onboard::AvoidanceParams params{};  ///< max_vx_mps = vmax, default_height_m = cruise height
  bool steering = true;               ///< false: yaw rate forced to 0 (braking tests)
  /// Flight timer from the first processed frame (the app's ToFly); 0 = none.
  double flight_time_s = 0.0;
};

/// Converts the IDL frame into the core's input (same zone order).
[[nodiscard]] onboard::DepthFrame to_core_frame(const idl::DepthFrame& frame) noexcept;

class PaperController final : public Controller {
 public:
  explicit PaperController(const PaperControllerConfig& config);
  void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                std::vector<idl::Command>* commands) override;

  /// Per-drone decision statistics (frames seen per branch), for summaries and tests.
  struct DroneStats {
    std::uint64_t frames = 0;
    std::uint64_t branch_frames[onboard::kBranchCount]{};
    std::uint64_t dead_end_frames = 0;
  };
  [[nodiscard]] const DroneStats* stats(std::uint16_t drone_id) const noexcept;

 private:
  struct DroneSlot {
    explicit DroneSlot(const onboard::AvoidanceParams& p) : core(p), supervisor(p) {}
    onboard::AvoidanceCore core;
    onboard::Supervisor supervisor;
    bool takeoff_sent = false;
    bool flying = false;  // from the latest state
    bool landing_sent = false;
    float battery_v = 4.2f;
    std::uint32_t seq = 0;
    DroneStats stats;
  };
  DroneSlot& slot(std::uint16_t drone_id);

  PaperControllerConfig config_;
  std::unordered_map<std::uint16_t, std::unique_ptr<DroneSlot>> drones_;
};

}  // namespace tofpilot::sim
