// SPDX-License-Identifier: Apache-2.0
// One Crazyflie on the DDS topics: a thread that keeps the link (connect, reconnect and rebuild
// the log blocks after a loss), turns telemetry into DroneState and ToF frames into DepthFrame,
// reports LinkStatus every second, and flies the drone from Command: high-level take-off and
// land, hover setpoints streamed at a steady rate, the emergency stop, and a deadman that holds
// position when commands stop, then lands, and never replays a stale velocity.
// Also the crazyflies.yaml format (docs/bridge.md).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "tofpilot/bridge/crazyflie_client.hpp"
#include "tofpilot/bridge/link.hpp"
#include "tofpilot/host/error.hpp"
#include "tofpilot/idl/messages.hpp"

namespace tofpilot::bridge {

/// Per-drone settings; `defaults:` < `types: <type>:` < the drone's own entry.
struct DroneSettings {
  double setpoint_hz = 50.0;  ///< hover setpoint stream while commanded (crtp.md §15: 20-50)
  double hold_after_s = 0.3;  ///< no command this long: hover in place (0 = never)
  double land_after_s = 5.0;  ///< no command this long: land (0 = hold until the battery)
  double unreachable_after_s = 1.0;  ///< nothing heard this long: the link is down
  double reconnect_every_s = 1.0;
  double takeoff_duration_s = 2.0;
  double land_duration_s = 2.5;
  std::uint16_t state_period_ms = 20;  ///< log blocks: 50 Hz DroneState
  /// Which frame the drone's position is in (DroneState.position_frame): "auto" from its decks
  /// at connect (Lighthouse or Loco deck: world; flow deck alone: odometry; else unknown),
  /// "world" when something the decks do not show gives a shared frame (motion capture
  /// feeding the estimator), "odometry" to say so outright.
  std::string positioning = "auto";
};

struct DroneEntry {
  std::uint16_t id = 0;
  std::string uri;
  std::string type;
  /// Where the drone's own frame sits in the world: its estimate starts at zero where it boots.
  double x_m = 0, y_m = 0, yaw_deg = 0;
  DroneSettings settings;
};

struct BridgeConfig {
  std::vector<DroneEntry> drones;
};

/// A config file that cannot be used; the message names the file and the key.
class BridgeConfigError : public Error {
 public:
  using Error::Error;
};

/// @throws BridgeConfigError (missing file, bad YAML, unknown key, bad URI, duplicate id, ...).
[[nodiscard]] BridgeConfig load_bridge_config(const std::string& path);
[[nodiscard]] BridgeConfig parse_bridge_config(const std::string& yaml_text,
                                               const std::string& source_name);

class DroneBridge {
 public:
  /// Where the drone's traffic goes (called from the drone's thread).
  struct Outputs {
    std::function<void(const idl::DroneState&)> state;
    std::function<void(const idl::DepthFrame&)> depth;
    std::function<void(const idl::LinkStatus&)> link;
    std::function<void(const std::string&)> event;  ///< human-readable, for the log
  };

  DroneBridge(DroneEntry entry, std::unique_ptr<Link> link, TocCache* cache, Outputs outputs);
  /// A command for this drone (any thread). An emergency stop and its reset are never queued
  /// behind other commands nor dropped when a flood fills the queue.
  void on_command(const idl::Command& command);
  /// Runs until `stop`; then lands the drone if it was being flown.
  void run(const std::atomic<bool>& stop);

  [[nodiscard]] const DroneEntry& entry() const noexcept { return entry_; }

 private:
  using Clock = std::chrono::steady_clock;
  void try_connect(Clock::time_point now);
  void publish_link(Clock::time_point now);
  void apply_commands(Clock::time_point now);
  /// The emergency stop: sent at once, latched, resent while the drone still says it flies.
  void apply_estop(Clock::time_point now);
  /// The frame the drone's position is in, from the config or its decks (at connect).
  idl::PositionFrame judge_frame();
  void stream(Clock::time_point now);
  void publish_telemetry(const CrazyflieTelemetry& t);
  void publish_frame(const protocol::TofFrameData& f);
  void event(const std::string& text);

  DroneEntry entry_;
  std::unique_ptr<Link> link_;
  CrazyflieClient client_;
  Outputs out_;
  std::mutex mutex_;
  std::deque<idl::Command> inbox_;
  std::mutex estop_mutex_;
  std::deque<idl::CommandMode> estop_queue_;  // stops and the ground's resets, in order

  idl::LinkState state_ = idl::LinkState::kConnecting;
  std::uint32_t reconnects_ = 0;
  bool was_connected_ = false;
  bool reported_absent_ = false;
  Clock::time_point last_telemetry_{};
  Clock::time_point last_keepalive_{};
  Clock::time_point next_echo_{};
  std::deque<std::pair<Clock::time_point, double>> round_trips_ms_;  // the last second's
  Clock::time_point next_connect_{};
  Clock::time_point next_link_{};
  Clock::time_point next_setpoint_{};
  // Flying from commands.
  bool streaming_ = false;
  bool holding_ = false;
  bool grounded_ = false;  // after a land or stop: velocity setpoints wait for a take-off
  // After an emergency stop, until the ground resets it: nothing is forwarded that could make
  // the drone fly (a Crazyflie locks itself too, until it is rebooted).
  bool estop_latched_ = false;
  bool refusal_reported_ = false;
  Clock::time_point next_estop_{};
  idl::FlightMode last_mode_ = idl::FlightMode::kLanded;     // as the drone last reported it
  float reported_z_m_ = 0.0f;                                // its height then
  idl::PositionFrame frame_ = idl::PositionFrame::kUnknown;  // judged at connect
  Clock::time_point last_command_{};
  idl::Command setpoint_{};
  float hold_z_m_ = 0.0f;
  float last_z_m_ = 0.0f;
  std::uint32_t state_seq_ = 0;
  std::uint32_t depth_seq_ = 0;
  std::uint32_t link_seq_ = 0;
  LinkCounters last_counters_{};
  Clock::time_point last_rate_time_{};
};

}  // namespace tofpilot::bridge
