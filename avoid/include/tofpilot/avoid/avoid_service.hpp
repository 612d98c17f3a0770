// SPDX-License-Identifier: Apache-2.0
// The avoidance core as a service over the IDL messages, for any number of drones: what
// `tofpilot avoid` runs behind DDS and what the simulator's in-process controller runs. Host
// only (it keeps per-drone state in a map); the per-frame work is the allocation-free core.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/supervisor.hpp"
#include "tofpilot/onboard/tofpilot_policy.hpp"

namespace tofpilot::avoid {

/// Keeping drones apart, on top of the paper policy (which sees another drone only when it
/// is close, ahead and big enough in a zone). Uses every drone's reported position where it can
/// be compared: in the shared world frame (DroneState.position_frame: an absolute positioning
/// system, or the simulator's world) it keeps swarms apart; odometry (flow deck: from a known
/// start, then drifting) is used as a best effort only; an unknown frame never. A drone flying
/// in a swarm with anything but world positions is warned about and counted (blind_frames).
struct SwarmGuardConfig {
  bool enabled = true;
  float stop_distance_m = 0.6f;       ///< centre to centre: no forward speed toward a drone closer
  float slow_distance_m = 1.2f;       ///< forward speed scaled down from here
  float cone_half_angle_deg = 90.0f;  ///< "ahead" is within this of the heading
  float yield_yaw_rate_dps = 90.0f;   ///< turn away from a drone ahead (both turn right head-on)
  /// No turn toward a side of the frame with a valid target closer than this.
  float turn_clearance_m = 0.5f;
  /// Centre to centre: two drones closer than this (stopped side by side, say, with the hover
  /// drift bringing them together) back apart, at up to back_off_mps.
  float personal_space_m = 0.35f;
  float back_off_mps = 0.1f;
};

/// Which policy decides: the paper's (frame-exact, the reference) or tofpilot's (a memory of
/// what it has seen, moved with the state estimate; docs/onboard.md).
enum class Policy : std::uint8_t { kPaper, kTofpilot };
[[nodiscard]] const char* to_string(Policy policy) noexcept;
/// "paper" or "tofpilot"; false for anything else.
[[nodiscard]] bool parse_policy(const std::string& name, Policy* out) noexcept;

struct AvoidServiceConfig {
  onboard::AvoidanceParams params{};  ///< max_vx_mps = vmax, default_height_m = cruise height
  Policy policy = Policy::kPaper;
  /// The tofpilot policy's tunables; its vmax and cruise height are taken from `params`.
  onboard::TofpilotParams tofpilot{};
  bool steering = true;  ///< false: yaw rate sent as 0 (braking experiments)
  /// Flight timer from the first processed frame (the app's ToFly); 0 = none.
  double flight_time_s = 0.0;
  /// Send a take-off when a drone is seen landed for the first time (the paper's app does;
  /// over DDS the ground station usually commands take-off instead).
  bool auto_takeoff = false;
  /// No depth frame for this many frame periods while flying: stop-and-hold and a warning.
  double frame_timeout_periods = 3.0;
  std::uint16_t source_id = 1;  ///< Command.source_id of what this service sends
  /// Command.sender of what this service sends: random per process, so that two avoidance
  /// participants commanding one drone see each other (0 in single-process use).
  std::uint32_t sender = 0;
  /// A standby takes over after the other participant has been silent this long (drone clock)
  /// while the drone flies: longer than a scheduling hiccup, so two healthy participants do not
  /// swap; the simulator's (or bridge's) deadman holds the drone meanwhile.
  double takeover_after_s = 1.0;
  /// The tofpilot policy lands only after it stopped, looked around and found nothing
  /// within its land_clear_m (a lamp's base, a chair's legs): for at most this long.
  double land_clear_wait_s = 12.0;
  SwarmGuardConfig swarm{};
  /// Answer every depth frame with exactly one command stamped with the frame's time: the
  /// decision, a land, or an idle (no-op) when there is nothing to say. A lockstep transport
  /// waits for these; a radio link drops the idles.
  bool ack_every_frame = false;
};

/// The core's input from the IDL frame (same zone order).
[[nodiscard]] onboard::DepthFrame to_core_frame(const idl::DepthFrame& frame) noexcept;

/// What one call produced: send the commands and decisions, log the warnings.
struct AvoidOutput {
  std::vector<idl::Command> commands;
  std::vector<idl::AvoidanceDecision> decisions;
  std::vector<std::string> warnings;
  void clear() {
    commands.clear();
    decisions.clear();
    warnings.clear();
  }
};

/// One AvoidanceCore + Supervisor per drone id, kept from the first message of that drone.
/// Time is the drone's clock (DroneState.stamp_ns, DepthFrame.drone_stamp_ns), so the service
/// runs as fast as the simulator feeds it and stays deterministic.
class AvoidService {
 public:
  explicit AvoidService(const AvoidServiceConfig& config);

  void on_state(const idl::DroneState& state, AvoidOutput* out);
  /// A drone this service does not command: only its position matters (the swarm guard).
  void observe_state(const idl::DroneState& state);
  void on_depth(const idl::DepthFrame& frame, AvoidOutput* out);
  /// Commands from others (the ground station, source 0): take-off starts a fresh flight;
  /// land and emergency stop silence this service for that drone until the next take-off
  /// (velocity setpoints would override a landing). Own commands are ignored.
  /// A command of our source from another sender is a second avoidance participant for the
  /// same drone. Exactly one keeps commanding: the one that has sent more commands to that
  /// drone (the lower sender id when about equal); the other reports it and stands by: it keeps
  /// its core current but sends nothing, and takes over when the other has been silent for
  /// takeover_after_s while the drone flies.
  void on_command(const idl::Command& command, AvoidOutput* out);
  /// True while another avoidance participant commands that drone and this one stands by.
  [[nodiscard]] bool standing_by(std::uint16_t drone_id) const noexcept;

  /// Per-drone counters, for summaries and tests.
  struct DroneStats {
    std::uint64_t frames = 0;  ///< frames the core decided on
    std::uint64_t branch_frames[onboard::kBranchCount]{};
    std::uint64_t dead_end_frames = 0;
    std::uint64_t frame_timeouts = 0;    ///< stop-and-hold episodes
    std::uint64_t standby_episodes = 0;  ///< times this service stood by for another one
    std::uint64_t takeovers = 0;         ///< times it took over from a silent one
    std::uint64_t guard_frames = 0;      ///< frames whose setpoint the swarm guard changed
    /// Frames decided in a swarm whose positions the guard could not compare (not all in the
    /// shared world frame): nothing but the sensor kept this drone apart from the others.
    std::uint64_t blind_frames = 0;
  };
  [[nodiscard]] const DroneStats* stats(std::uint16_t drone_id) const noexcept;
  [[nodiscard]] const AvoidServiceConfig& config() const noexcept { return config_; }
  /// Drones heard so far.
  [[nodiscard]] std::size_t drone_count() const noexcept { return drones_.size(); }

 private:
  struct Drone {
    Drone(const onboard::AvoidanceParams& p, const onboard::TofpilotParams& t)
        : core(p), tofpilot(t), supervisor(p) {}
    onboard::AvoidanceCore core;
    onboard::TofpilotPolicy tofpilot;
    onboard::MotionEstimate motion;  // from the last state estimate
    float last_yaw_deg = 0.0f;
    std::uint64_t last_state_ns = 0;
    bool has_state = false;
    onboard::Supervisor supervisor;
    bool takeoff_sent = false;
    bool flying = false;
    bool silenced = false;  // the ground landed or stopped it
    bool landing_sent = false;
    bool holding = false;  // frames missing: stop-and-hold sent
    float battery_v = 4.2f;
    float hold_z_m = 0.0f;  // the last commanded height
    std::uint64_t last_frame_ns = 0;
    std::uint64_t land_due_ns = 0;  // drone clock when the supervisor first said land
    bool seen_frame = false;
    std::uint32_t last_frame_seq = 0;
    std::uint64_t last_frame_stamp_ns = 0;  // of the last frame itself (last_frame_ns moves)
    std::vector<idl::Command> last_answer;  // what the last frame got (resent for a repeat)
    std::uint32_t seq = 0;
    std::uint32_t decision_seq = 0;
    bool standby = false;               // another avoidance participant commands this drone
    std::uint64_t foreign_last_ns = 0;  // drone clock of its last command
    bool foreign_reported = false;
    bool blind_reported = false;          // the "swarm without a shared frame" warning was given
    std::uint64_t conflict_since_ns = 0;  // drone clock of the first contact
    DroneStats stats;
  };
  Drone& drone(std::uint16_t id);
  /// True when the drone may land now (see land_clear_wait_s); until then the tofpilot
  /// policy prepares its landing.
  [[nodiscard]] bool ready_to_land(Drone& d, std::uint64_t now_ns) const;
  void update_motion(Drone& d, const idl::DroneState& state);
  /// The policy's setpoint for this frame into `c`; they fill the decision message.
  void decide_paper(Drone& d, const idl::DepthFrame& frame, idl::Command* c,
                    idl::AvoidanceDecision* m);
  void decide_tofpilot(Drone& d, const idl::DepthFrame& frame, idl::Command* c,
                       idl::AvoidanceDecision* m);
  /// Changes a velocity setpoint to keep away from the other drones; true if it did.
  bool apply_swarm_guard(const idl::DepthFrame& frame, idl::Command* c) const;
  struct Neighbour {
    float x_m = 0.0f;
    float y_m = 0.0f;
    float yaw_deg = 0.0f;
    idl::PositionFrame frame = idl::PositionFrame::kUnknown;
    bool up = false;  // flying, taking off or landing
  };
  /// In a swarm (another drone up) without positions it can compare: its own or another up
  /// drone's position is not in the shared world frame.
  [[nodiscard]] bool flies_blind(std::uint16_t id) const;
  std::map<std::uint16_t, Neighbour> neighbours_;
  void decide(const idl::DepthFrame& frame, AvoidOutput* out);
  void on_depth_active(Drone& d, const idl::DepthFrame& frame, AvoidOutput* out);
  idl::Command command(Drone& d, std::uint16_t id, idl::CommandMode mode, std::uint64_t now_ns);

  AvoidServiceConfig config_;
  std::uint64_t takeover_after_ns_;
  std::uint64_t frame_timeout_ns_;
  std::map<std::uint16_t, std::unique_ptr<Drone>> drones_;  // ordered: deterministic output
};

}  // namespace tofpilot::avoid
