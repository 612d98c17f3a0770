// SPDX-License-Identifier: Apache-2.0
// tofpilot::ground — the ground station: watches every drone on the topics (state, truth, depth,
// decision, command, link, clock), judges each link's health, and commands take-off, land and
// emergency stop. It knows the drones only through the topics, so a simulated drone, an
// emulated one behind the bridge and a real one look the same.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tofpilot/dds/participant.hpp"
#include "tofpilot/idl/messages.hpp"

namespace tofpilot::ground {

struct StationConfig {
  dds::ParticipantConfig dds{};
  std::set<std::uint16_t> drones;  ///< empty: every drone seen
  double rate_window_s = 2.0;      ///< topic rates are counted over this window
  double stale_after_s = 0.5;      ///< no state for this long: link "stale"
  double lost_after_s = 2.0;       ///< no state for this long: link "lost"
};

/// How the ground sees one drone's link, judged from the age of its last state.
enum class LinkHealth : std::uint8_t { kOk, kStale, kLost };
[[nodiscard]] std::string_view to_string(LinkHealth h) noexcept;  ///< "ok" / "stale" / "lost"

/// A topic's traffic for one drone, as received here.
struct TopicTraffic {
  double rate_hz = 0.0;  ///< samples per second over the rate window
  double age_s = -1.0;   ///< since the last sample; -1 = never received
  std::uint64_t count = 0;
};

struct DroneView {
  std::uint16_t drone_id = 0;
  std::optional<idl::DroneState> state;  ///< latest estimate
  std::optional<idl::DroneState> truth;  ///< latest simulator ground truth (simulation only)
  std::optional<idl::AvoidanceDecision> decision;
  std::optional<idl::Command> command;  ///< latest command from any source
  std::optional<idl::LinkStatus> link;  ///< from the bridge, if one publishes it
  TopicTraffic depth, state_traffic, command_traffic, decision_traffic;
  LinkHealth health = LinkHealth::kLost;
  /// Distinct DataWriters of its state heard within the stale window: more than one means a
  /// spoofer or a second simulator or bridge for one drone (an alert).
  int state_publishers = 0;
  /// Distinct avoidance participants (Command.sender of source 1) heard within the rate window:
  /// more than one means two controllers for one drone.
  int avoid_senders = 0;
  std::vector<std::string> alerts;
};

struct StationView {
  double uptime_s = 0.0;
  std::optional<idl::SimClock> clock;
  double clock_age_s = -1.0;
  std::vector<DroneView> drones;  ///< by drone id
  std::vector<std::string> alerts;
};

/// How a ground command ended for one drone.
enum class CommandResult : std::uint8_t {
  kConfirmed,  ///< a new state showed the command's effect in time
  kAlready,    ///< the drone's state showed the effect before the command was sent
  kRefused,    ///< the drone's state says it will not (take-off while the e-stop is latched)
  kTimedOut,   ///< no state showing it arrived in time
};
/// "confirmed" / "already" / "refused" / "timed_out".
[[nodiscard]] std::string_view to_string(CommandResult r) noexcept;

/// What a ground command achieved for one drone.
struct CommandOutcome {
  std::uint16_t drone_id = 0;
  CommandResult result = CommandResult::kTimedOut;
  /// The flight mode that showed the effect (kConfirmed, kAlready).
  std::optional<idl::FlightMode> flight_mode;
  double latency_ms = 0.0;  ///< from sending to that state (the round trip through the drone)
  std::string detail;       ///< for people: "landing", "already landed", "no state ... 3.0 s"
  /// While unconfirmed: what the drone's state publishers said, when more than one disagree.
  std::string publishers_disagree;

  /// The drone shows the effect, now or from before.
  [[nodiscard]] bool confirmed() const noexcept {
    return result == CommandResult::kConfirmed || result == CommandResult::kAlready;
  }
};

class GroundStation {
 public:
  /// @throws dds::DdsError when the participant or an endpoint cannot be created.
  explicit GroundStation(const StationConfig& config);
  ~GroundStation();
  GroundStation(const GroundStation&) = delete;
  GroundStation& operator=(const GroundStation&) = delete;

  /// A consistent snapshot, judged at the time of the call.
  [[nodiscard]] StationView view() const;
  /// Drones heard so far (state or truth), by id.
  [[nodiscard]] std::vector<std::uint16_t> drones() const;
  /// Waits until a drone has been heard or `timeout` passes; waits for the listed ones if any.
  bool wait_for_drones(const std::set<std::uint16_t>& wanted, std::chrono::milliseconds timeout);
  /// Waits until the command topic has a reader (someone to obey); false on timeout.
  bool wait_for_command_reader(std::chrono::milliseconds timeout);

  /// Sends `mode` (source 0, the ground) to every drone in `targets` at once, then waits up to
  /// `timeout` for each drone's state to show the effect: take-off -> taking off or flying;
  /// land -> landing, landed, crashed or stopped; emergency stop -> stopped (latched) or
  /// crashed; reset -> landed. Only new samples count (their seq moved on since the send), and
  /// only when every publisher of the drone's state heard at the send (within lost_after_s)
  /// agrees: a spoofed state cannot confirm anything, and a publisher gone quiet blocks the
  /// confirmation. The stop is always sent, also to drones whose state says they are down, on
  /// tofpilot/estop and tofpilot/command. The reset goes on tofpilot/estop only, and only to a
  /// drone whose every publisher says stopped (refused otherwise, and resending ends as soon
  /// as one says it is up). Resent every 100 ms to the drones that have not shown it yet;
  /// latency counts from the first send.
  std::vector<CommandOutcome> command(const std::vector<std::uint16_t>& targets,
                                      idl::CommandMode mode, float height_m,
                                      std::chrono::milliseconds timeout);
  [[nodiscard]] std::uint32_t sender() const noexcept { return sender_; }

 private:
  struct Impl;
  struct Snapshot;
  struct Verdict;
  /// The drone's state publishers now and their seq; the caller holds the lock.
  [[nodiscard]] Snapshot snapshot(std::uint16_t id) const;
  /// What the drone's state publishers say about `mode` (since `sent`, if given); the caller
  /// holds the lock.
  [[nodiscard]] Verdict judge(std::uint16_t id, idl::CommandMode mode, const Snapshot* sent) const;
  std::unique_ptr<Impl> impl_;
  std::uint32_t sender_ = 0;
};

}  // namespace tofpilot::ground
