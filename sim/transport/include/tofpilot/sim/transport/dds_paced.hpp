// SPDX-License-Identifier: Apache-2.0
// The simulator's DDS side when it runs on its own clock (`sim serve --realtime | --rate X`):
// every tick publishes what the drones produced and applies whatever commands have arrived,
// never waiting. Stands in for the bridge as well as the drone, so it has the bridge's deadman:
// when a drone's velocity setpoints stop, it holds the drone in place (zero velocity at the
// last height) and then lands it, instead of replaying a stale velocity or letting the
// Crazyflie's watchdog cut the motors in the air.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "tofpilot/dds/estop_inbox.hpp"
#include "tofpilot/dds/participant.hpp"
#include "tofpilot/sim/controller.hpp"
#include "tofpilot/sim/engine.hpp"

namespace tofpilot::sim {

inline constexpr std::uint16_t kSimulatorSource = idl::command_source::kSimulator;

/// The simulator's own commands (source 2), for both DDS sides: the take-off of every drone the
/// first time it is seen landed (as the paper's app does by itself), and the deadman's holds
/// and landings. Each is applied by the engine and also published, for the record and the
/// ground's view.
class OwnCommands {
 public:
  /// @throws dds::DdsError.
  OwnCommands(dds::Participant& participant, bool takeoff, float takeoff_height_m);
  ~OwnCommands();
  /// A published command from the simulator.
  idl::Command make(std::uint16_t drone, idl::CommandMode mode, std::uint64_t now_ns, float z_m);
  /// Appends a take-off for a drone seen landed for the first time (if take-off is on);
  /// true when it sent one.
  bool take_off_new(const idl::DroneState& state, std::uint64_t now_ns,
                    std::vector<idl::Command>* commands);
  void flush(std::chrono::milliseconds timeout);

 private:
  bool takeoff_;
  float takeoff_height_m_;
  std::unique_ptr<dds::Writer<idl::Command>> writer_;
  std::set<std::uint16_t> took_off_;
  std::uint32_t seq_ = 0;
};

struct DdsPacedOptions {
  bool takeoff = true;  ///< take off every drone seen landed at its first state (source 2)
  float takeoff_height_m = 0.6f;
  /// Simulated seconds without a setpoint after which the drone is held in place; 0 = never
  /// (the drone's own watchdog then levels it out at 0.5 s and cuts the motors at 2 s).
  double hold_after_s = 0.3;
  /// Simulated seconds without a setpoint after which a held drone is landed; 0 = hold until
  /// the battery runs low.
  double land_after_s = 5.0;
};

/// Writes one tick's DroneState and DepthFrame samples and returns the commands that arrived.
class DdsPacedController final : public Controller {
 public:
  /// `participant` must outlive the controller; the emergency stop gets a participant of its
  /// own on the same domain (dds::EstopInbox). @throws dds::DdsError.
  DdsPacedController(dds::Participant& participant, const DdsPacedOptions& options);
  ~DdsPacedController() override;
  void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                std::vector<idl::Command>* commands) override;

  struct Counters {
    std::uint64_t states_sent = 0;
    std::uint64_t frames_sent = 0;
    std::uint64_t commands_applied = 0;
    std::uint64_t holds = 0;  ///< deadman hold episodes
    std::uint64_t deadman_landings = 0;
    std::uint64_t setpoints_dropped = 0;  ///< velocity after a land or stop, before a take-off
  };
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  /// Waits (bounded) until the readers acknowledged the last states and commands: call before
  /// leaving, so subscribers see the final landed states.
  void flush(std::chrono::milliseconds timeout);
  /// Deadman events since the last call ("drone 2: no setpoint for 0.3 s, holding"), to log.
  std::vector<std::string> take_events();

 private:
  struct Drone {
    bool streaming = false;  // the last command was a velocity setpoint from a controller
    double last_setpoint_s = 0.0;
    float z_m = 0.0f;
    bool holding = false;
    bool landed_by_deadman = false;
    bool grounded = false;  // landed or stopped by a command: setpoints wait for a take-off
    double last_hold_sent_s = -1.0;
  };
  DdsPacedOptions options_;
  std::unique_ptr<dds::Writer<idl::DroneState>> states_;
  std::unique_ptr<dds::Writer<idl::DepthFrame>> frames_;
  OwnCommands own_;
  std::unique_ptr<dds::Reader<idl::Command>> commands_;
  std::unique_ptr<dds::EstopInbox> estop_;  ///< tofpilot/estop, applied before anything else
  std::map<std::uint16_t, Drone> drones_;
  std::vector<idl::Command> in_;
  std::vector<std::string> events_;
  Counters counters_;
};

/// The simulation-only topics: ground truth (tofpilot/truth) and time (tofpilot/clock).
class SimTopicWriters {
 public:
  /// @throws dds::DdsError.
  explicit SimTopicWriters(dds::Participant& participant);
  ~SimTopicWriters();
  /// Every drone's true state, stamped with the simulation time.
  void publish_truth(const Simulation& sim, std::uint16_t first_drone_id);
  void publish_clock(const Simulation& sim, idl::ClockPacing pacing, double rate);
  void flush(std::chrono::milliseconds timeout);

 private:
  std::unique_ptr<dds::Writer<idl::DroneState>> truth_;
  std::unique_ptr<dds::Writer<idl::SimClock>> clock_;
  std::vector<std::uint32_t> truth_seq_;
  std::uint32_t clock_seq_ = 0;
};

}  // namespace tofpilot::sim
