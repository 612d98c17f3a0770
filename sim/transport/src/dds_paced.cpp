// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/transport/dds_paced.hpp"

#include <chrono>
#include <cstdio>

#include "tofpilot/sim/drone_model.hpp"

namespace tofpilot::sim {
namespace {

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

}  // namespace

OwnCommands::OwnCommands(dds::Participant& participant, bool takeoff, float takeoff_height_m)
    : takeoff_(takeoff),
      takeoff_height_m_(takeoff_height_m),
      writer_(participant.create_writer<idl::Command>()) {}

OwnCommands::~OwnCommands() = default;

idl::Command OwnCommands::make(std::uint16_t drone, idl::CommandMode mode, std::uint64_t now_ns,
                               float z_m) {
  idl::Command c{};
  c.drone_id = drone;
  c.mode = mode;
  c.source_id = kSimulatorSource;
  c.seq = ++seq_;
  c.stamp_ns = now_ns;
  c.z_m = z_m;
  writer_->write(c);
  return c;
}

bool OwnCommands::take_off_new(const idl::DroneState& state, std::uint64_t now_ns,
                               std::vector<idl::Command>* commands) {
  if (!takeoff_ || state.flight_mode != idl::FlightMode::kLanded) return false;
  if (!took_off_.insert(state.drone_id).second) return false;
  commands->push_back(make(state.drone_id, idl::CommandMode::kTakeOff, now_ns, takeoff_height_m_));
  return true;
}

void OwnCommands::flush(std::chrono::milliseconds timeout) {
  writer_->wait_for_acknowledgments(timeout);
}

DdsPacedController::DdsPacedController(dds::Participant& participant,
                                       const DdsPacedOptions& options)
    : options_(options), own_(participant, options.takeoff, options.takeoff_height_m) {
  states_ = participant.create_writer<idl::DroneState>();
  frames_ = participant.create_writer<idl::DepthFrame>();
  commands_ = participant.create_reader<idl::Command>();
  estop_ = std::make_unique<dds::EstopInbox>(participant.config());
}

DdsPacedController::~DdsPacedController() = default;

void DdsPacedController::flush(std::chrono::milliseconds timeout) {
  states_->wait_for_acknowledgments(timeout);
  own_.flush(timeout);
}

std::vector<std::string> DdsPacedController::take_events() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

void DdsPacedController::exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                                  std::vector<idl::Command>* commands) {
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  for (const DroneUplink& up : uplinks) {
    if (!up.state) continue;
    states_->write(*up.state);
    ++counters_.states_sent;
    own_.take_off_new(*up.state, now_ns, commands);
  }
  for (const DroneUplink& up : uplinks) {
    if (!up.depth) continue;
    frames_->write(*up.depth);
    ++counters_.frames_sent;
  }

  // The emergency stop and its reset first, from their own path, then the command topic,
  // where a reset is never taken (a copy delayed by a flood would clear a newer stop).
  in_ = estop_->take();
  const std::size_t from_estop = in_.size();
  commands_->take(&in_);
  for (std::size_t i = 0; i < in_.size(); ++i) {
    const idl::Command& c = in_[i];
    if (i >= from_estop && c.mode == idl::CommandMode::kResetEmergencyStop) continue;
    if (c.source_id == kSimulatorSource || c.mode == idl::CommandMode::kIdle) continue;
    Drone& d = drones_[c.drone_id];
    // After a land or a stop, a velocity setpoint still on its way (sent before its sender
    // heard of the land) must not pull the drone back up: only a take-off re-arms them.
    if (c.mode == idl::CommandMode::kLand || c.mode == idl::CommandMode::kEmergencyStop ||
        c.mode == idl::CommandMode::kResetEmergencyStop) {
      d.grounded = true;
    } else if (c.mode == idl::CommandMode::kTakeOff) {
      d.grounded = false;
    } else if (c.mode == idl::CommandMode::kVelocity && d.grounded) {
      ++counters_.setpoints_dropped;
      continue;
    }
    d.streaming = c.mode == idl::CommandMode::kVelocity;
    if (d.streaming) {
      d.last_setpoint_s = now_s;
      d.z_m = c.z_m;
      if (d.holding || d.landed_by_deadman) {
        events_.push_back("drone " + std::to_string(c.drone_id) +
                          ": setpoints are back, flight resumes");
      }
      d.holding = false;
      d.landed_by_deadman = false;
    }
    commands->push_back(c);
    ++counters_.commands_applied;
  }

  // Deadman: only after velocity setpoints (a landing or a stop is left alone).
  for (auto& [id, d] : drones_) {
    if (!d.streaming || options_.hold_after_s <= 0.0) continue;
    const double silent_s = now_s - d.last_setpoint_s;
    if (options_.land_after_s > 0.0 && silent_s >= options_.land_after_s) {
      commands->push_back(own_.make(id, idl::CommandMode::kLand, now_ns, 0.0f));
      events_.push_back("drone " + std::to_string(id) + ": no setpoint for " +
                        seconds(options_.land_after_s) + ", landing");
      ++counters_.deadman_landings;
      d.streaming = false;
      d.holding = false;
      d.landed_by_deadman = true;
      continue;
    }
    if (silent_s < options_.hold_after_s) continue;
    if (!d.holding) {
      d.holding = true;
      ++counters_.holds;
      events_.push_back("drone " + std::to_string(id) + ": no setpoint for " +
                        seconds(options_.hold_after_s) + " (controller gone?), holding position");
    }
    // Fed well inside the drone's 0.5 s watchdog.
    if (d.last_hold_sent_s < 0.0 || now_s - d.last_hold_sent_s >= 0.1) {
      commands->push_back(own_.make(id, idl::CommandMode::kVelocity, now_ns, d.z_m));
      d.last_hold_sent_s = now_s;
    }
  }
}

SimTopicWriters::SimTopicWriters(dds::Participant& participant) {
  dds::WriterOptions truth_options;
  truth_options.topic = "tofpilot/truth";
  truth_ = participant.create_writer<idl::DroneState>(truth_options);
  clock_ = participant.create_writer<idl::SimClock>();
}

SimTopicWriters::~SimTopicWriters() = default;

void SimTopicWriters::publish_truth(const Simulation& sim, std::uint16_t first_drone_id) {
  truth_seq_.resize(static_cast<std::size_t>(sim.drone_count()));
  for (int i = 0; i < sim.drone_count(); ++i) {
    idl::DroneState s{};
    sim.drone(i).fill_truth(&s);
    s.drone_id = static_cast<std::uint16_t>(first_drone_id + i);
    s.seq = ++truth_seq_[static_cast<std::size_t>(i)];
    s.stamp_ns = sim.time_ns();
    truth_->write(s);
  }
}

void SimTopicWriters::flush(std::chrono::milliseconds timeout) {
  clock_->wait_for_acknowledgments(timeout);
}

void SimTopicWriters::publish_clock(const Simulation& sim, idl::ClockPacing pacing, double rate) {
  idl::SimClock c{};
  c.pacing = pacing;
  c.drone_count = static_cast<std::uint16_t>(sim.drone_count());
  c.seq = ++clock_seq_;
  c.sim_time_ns = sim.time_ns();
  c.wall_stamp_ns =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  c.rate = static_cast<float>(rate);
  clock_->write(c);
}

}  // namespace tofpilot::sim
