// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/paper_controller.hpp"

#include <cmath>

namespace tofpilot::sim {

onboard::DepthFrame to_core_frame(const idl::DepthFrame& frame) noexcept {
  onboard::DepthFrame out;
  out.resolution = frame.resolution == 4 ? onboard::Resolution::k4x4 : onboard::Resolution::k8x8;
  out.distance_mm = frame.distance_mm;
  out.nb_target = frame.nb_target;
  out.status = frame.status;
  return out;
}

PaperController::PaperController(const PaperControllerConfig& config) : config_(config) {
  config_.params.flight_time_limit_ms =
      static_cast<std::uint32_t>(std::llround(std::max(0.0, config_.flight_time_s) * 1000.0));
}

PaperController::DroneSlot& PaperController::slot(std::uint16_t drone_id) {
  auto it = drones_.find(drone_id);
  if (it == drones_.end()) {
    it = drones_.emplace(drone_id, std::make_unique<DroneSlot>(config_.params)).first;
  }
  return *it->second;
}

const PaperController::DroneStats* PaperController::stats(std::uint16_t drone_id) const noexcept {
  const auto it = drones_.find(drone_id);
  return it == drones_.end() ? nullptr : &it->second->stats;
}

void PaperController::exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                               std::vector<idl::Command>* commands) {
  const auto now_ms = static_cast<std::uint32_t>(now_ns / 1'000'000u);
  for (const DroneUplink& up : uplinks) {
    DroneSlot& d = slot(up.drone_id);
    auto command = [&](idl::CommandMode mode) {
      idl::Command c{};
      c.drone_id = up.drone_id;
      c.mode = mode;
      c.source_id = 1;  // avoidance core
      c.seq = ++d.seq;
      c.stamp_ns = now_ns;
      return c;
    };
    if (up.state) {
      const idl::FlightMode mode = up.state->flight_mode;
      d.flying = mode == idl::FlightMode::kFlying;
      d.battery_v = up.state->battery_v;
      if (!d.takeoff_sent && mode == idl::FlightMode::kLanded) {
        idl::Command c = command(idl::CommandMode::kTakeOff);
        c.z_m = config_.params.default_height_m;
        commands->push_back(c);
        d.takeoff_sent = true;
      }
    }
    // The app runs only on new frames and only while flying (paper_policy.md section 10).
    if (!up.depth || !d.flying || d.landing_sent) continue;
    const onboard::SupervisorAction action =
        d.supervisor.update(now_ms, d.battery_v, d.flying, /*charging=*/false);
    if (action == onboard::SupervisorAction::kLand) {
      commands->push_back(command(idl::CommandMode::kLand));
      d.landing_sent = true;
      continue;
    }
    if (action != onboard::SupervisorAction::kFly) continue;
    onboard::FrameDecision decision;
    d.core.step(to_core_frame(*up.depth), &decision);
    ++d.stats.frames;
    ++d.stats.branch_frames[static_cast<std::size_t>(decision.command.branch)];
    if (decision.command.dead_end) ++d.stats.dead_end_frames;
    idl::Command c = command(idl::CommandMode::kVelocity);
    c.vx_mps = decision.setpoint.vx_mps;
    c.vy_mps = decision.setpoint.vy_mps;
    c.yaw_rate_dps = config_.steering ? decision.setpoint.yaw_rate_dps : 0.0f;
    c.z_m = decision.setpoint.z_m;
    commands->push_back(c);
  }
}

}  // namespace tofpilot::sim
