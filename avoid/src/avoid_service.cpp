// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/avoid/avoid_service.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tofpilot::avoid {

onboard::DepthFrame to_core_frame(const idl::DepthFrame& frame) noexcept {
  onboard::DepthFrame out;
  out.resolution = frame.resolution == 4 ? onboard::Resolution::k4x4 : onboard::Resolution::k8x8;
  out.distance_mm = frame.distance_mm;
  out.nb_target = frame.nb_target;
  out.status = frame.status;
  return out;
}

namespace {

onboard::AvoidanceParams with_timer(onboard::AvoidanceParams p, double flight_time_s) {
  p.flight_time_limit_ms =
      static_cast<std::uint32_t>(std::llround(std::max(0.0, flight_time_s) * 1000.0));
  return p;
}

}  // namespace

AvoidService::AvoidService(const AvoidServiceConfig& config)
    : config_(config),
      takeover_after_ns_(
          static_cast<std::uint64_t>(std::llround(std::max(0.0, config.takeover_after_s) * 1e9))),
      frame_timeout_ns_(static_cast<std::uint64_t>(
          std::llround(config.frame_timeout_periods *
                       static_cast<double>(config.params.frame_period_s) * 1e9))) {
  config_.params = with_timer(config_.params, config_.flight_time_s);
  config_.tofpilot.max_vx_mps = config_.params.max_vx_mps;
  config_.tofpilot.cruise_height_m = config_.params.default_height_m;
  config_.tofpilot.frame_period_s = config_.params.frame_period_s;
}

const char* to_string(Policy policy) noexcept {
  return policy == Policy::kTofpilot ? "tofpilot" : "paper";
}

bool parse_policy(const std::string& name, Policy* out) noexcept {
  if (name == "paper") {
    *out = Policy::kPaper;
  } else if (name == "tofpilot") {
    *out = Policy::kTofpilot;
  } else {
    return false;
  }
  return true;
}

AvoidService::Drone& AvoidService::drone(std::uint16_t id) {
  auto it = drones_.find(id);
  if (it == drones_.end()) {
    it = drones_.emplace(id, std::make_unique<Drone>(config_.params, config_.tofpilot)).first;
  }
  return *it->second;
}

bool AvoidService::standing_by(std::uint16_t drone_id) const noexcept {
  const auto it = drones_.find(drone_id);
  return it != drones_.end() && it->second->standby;
}

const AvoidService::DroneStats* AvoidService::stats(std::uint16_t drone_id) const noexcept {
  const auto it = drones_.find(drone_id);
  return it == drones_.end() ? nullptr : &it->second->stats;
}

idl::Command AvoidService::command(Drone& d, std::uint16_t id, idl::CommandMode mode,
                                   std::uint64_t now_ns) {
  idl::Command c{};
  c.drone_id = id;
  c.mode = mode;
  c.source_id = config_.source_id;
  c.sender = config_.sender;
  c.seq = ++d.seq;
  c.stamp_ns = now_ns;  // the drone's clock: lockstep transports match on it
  return c;
}

void AvoidService::observe_state(const idl::DroneState& state) {
  Neighbour& n = neighbours_[state.drone_id];
  n.x_m = state.position_m[0];
  n.y_m = state.position_m[1];
  n.yaw_deg = state.yaw_deg;
  n.frame = state.position_frame;
  n.up = state.flight_mode == idl::FlightMode::kFlying ||
         state.flight_mode == idl::FlightMode::kTakingOff ||
         state.flight_mode == idl::FlightMode::kLanding;
}

bool AvoidService::flies_blind(std::uint16_t id) const {
  const auto self = neighbours_.find(id);
  if (self == neighbours_.end()) return false;
  bool others_up = false;
  bool all_world = self->second.frame == idl::PositionFrame::kWorld;
  for (const auto& [other_id, o] : neighbours_) {
    if (other_id == id || !o.up) continue;
    others_up = true;
    all_world = all_world && o.frame == idl::PositionFrame::kWorld;
  }
  return others_up && !all_world;
}

namespace {

/// Nearest valid target (status 5 or 9) in the left or right half of a frame, in m.
float nearest_on_side(const idl::DepthFrame& f, bool left) {
  const int n = f.resolution;
  float best = 1e9f;
  for (int row = 0; row < n; ++row) {
    for (int col = left ? 0 : n / 2; col < (left ? n / 2 : n); ++col) {
      const auto z = static_cast<std::size_t>(row * n + col);
      if (f.nb_target[z] == 0 || (f.status[z] != 5 && f.status[z] != 9)) continue;
      best = std::min(best, static_cast<float>(f.distance_mm[z]) * 1e-3f);
    }
  }
  return best;
}

}  // namespace

bool AvoidService::apply_swarm_guard(const idl::DepthFrame& frame, idl::Command* c) const {
  const std::uint16_t id = frame.drone_id;
  const SwarmGuardConfig& g = config_.swarm;
  const auto self_it = neighbours_.find(id);
  if (!g.enabled || self_it == neighbours_.end() || neighbours_.size() < 2) return false;
  const Neighbour& self = self_it->second;
  // A position in an unknown frame means nothing to another drone's. Odometry is used as a
  // best effort (it starts from a known spawn, then drifts): measured, ignoring it tripled the
  // drone-drone collisions of flow-deck swarms (docs/avoidance.md); flies_blind() warns of it.
  if (self.frame == idl::PositionFrame::kUnknown) return false;
  constexpr float kPi = 3.14159265358979f;
  const float yaw = self.yaw_deg * kPi / 180.0f;
  const float cone = g.cone_half_angle_deg * kPi / 180.0f;
  const float band = std::max(g.slow_distance_m - g.stop_distance_m, 1e-3f);
  float scale = 1.0f;
  float turn = 0.0f;
  float away_x_mps = 0.0f;  // body frame
  float away_y_mps = 0.0f;
  for (const auto& [other_id, o] : neighbours_) {
    // Parked and crashed drones count too: flying over one risks landing on it.
    if (other_id == id || o.frame == idl::PositionFrame::kUnknown) continue;
    const float dx = o.x_m - self.x_m;
    const float dy = o.y_m - self.y_m;
    const float dist = std::hypot(dx, dy);
    if (dist >= g.slow_distance_m || dist < 1e-3f) continue;
    float bearing = std::atan2(dy, dx) - yaw;  // body frame, counter-clockwise
    bearing = std::remainder(bearing, 2.0f * kPi);
    const float closeness = std::clamp((g.slow_distance_m - dist) / band, 0.0f, 1.0f);
    if (dist < g.personal_space_m) {
      // Too close in any direction: a slow step apart beats the contact the drift brings.
      const float push = g.back_off_mps * (g.personal_space_m - dist) / g.personal_space_m;
      away_x_mps -= push * std::cos(bearing);
      away_y_mps -= push * std::sin(bearing);
    }
    if (std::abs(bearing) < cone) {
      scale = std::min(scale, std::clamp((dist - g.stop_distance_m) / band, 0.0f, 1.0f));
      // Away from its side; head-on (within 5 deg) both turn right and pass.
      const float side = std::abs(bearing) < 5.0f * kPi / 180.0f ? -1.0f
                         : bearing > 0.0f                        ? -1.0f
                                                                 : 1.0f;
      turn += side * closeness;
    }
  }
  // Otherwise only slowing down and turning: the sensor looks forward, so moving sideways or
  // backwards to make room would be blind (and pushes drones into walls in a crowded room);
  // the step apart is slow and only within the personal space.
  if (scale >= 1.0f && turn == 0.0f && away_x_mps == 0.0f && away_y_mps == 0.0f) return false;
  if (c->vx_mps > 0.0f) c->vx_mps *= scale;
  c->vx_mps += away_x_mps;
  c->vy_mps += away_y_mps;
  // Never turn toward something the sensor sees close on that side (col 0 = the left).
  const float guard_turn = g.yield_yaw_rate_dps * std::clamp(turn, -1.0f, 1.0f);
  const bool blocked =
      guard_turn != 0.0f && nearest_on_side(frame, guard_turn > 0.0f) < g.turn_clearance_m;
  if (config_.steering && !blocked) c->yaw_rate_dps += guard_turn;
  return true;
}

void AvoidService::update_motion(Drone& d, const idl::DroneState& state) {
  onboard::MotionEstimate& m = d.motion;
  m.vx_mps = state.body_velocity_mps[0];
  m.vy_mps = state.body_velocity_mps[1];
  m.height_m = state.position_m[2];
  m.pitch_deg = state.pitch_deg;
  // The state carries the yaw, not its rate: the rate from two estimates.
  if (d.has_state && state.stamp_ns > d.last_state_ns) {
    float turned_deg = state.yaw_deg - d.last_yaw_deg;
    if (turned_deg > 180.0f) turned_deg -= 360.0f;
    if (turned_deg < -180.0f) turned_deg += 360.0f;
    m.yaw_rate_dps = turned_deg / (static_cast<float>(state.stamp_ns - d.last_state_ns) * 1e-9f);
  }
  d.last_yaw_deg = state.yaw_deg;
  d.last_state_ns = state.stamp_ns;
  d.has_state = true;
}

void AvoidService::on_state(const idl::DroneState& state, AvoidOutput* out) {
  observe_state(state);
  Drone& d = drone(state.drone_id);
  update_motion(d, state);
  const bool was_flying = d.flying;
  d.flying = state.flight_mode == idl::FlightMode::kFlying;
  d.battery_v = state.battery_v;
  if (config_.auto_takeoff && !d.takeoff_sent && !d.standby &&
      state.flight_mode == idl::FlightMode::kLanded) {
    idl::Command c = command(d, state.drone_id, idl::CommandMode::kTakeOff, state.stamp_ns);
    c.z_m = config_.params.default_height_m;
    out->commands.push_back(c);
    d.takeoff_sent = true;
  }
  if (d.flying && !was_flying) {
    // The frame clock starts when the drone is up (ranging starts after take-off).
    d.last_frame_ns = state.stamp_ns;
    d.hold_z_m = state.position_m[2];
  }
  if (!d.flying || d.silenced || d.landing_sent || d.standby) return;
  if (state.stamp_ns > d.last_frame_ns && state.stamp_ns - d.last_frame_ns > frame_timeout_ns_) {
    // Frames stopped: stop and hold rather than replay a stale velocity; keep the commander
    // fed so the drone hovers instead of tripping its watchdog.
    if (!d.holding) {
      d.holding = true;
      ++d.stats.frame_timeouts;
      out->warnings.push_back("drone " + std::to_string(state.drone_id) + ": no depth frame for " +
                              std::to_string((state.stamp_ns - d.last_frame_ns) / 1'000'000u) +
                              " ms: stop and hold");
    }
    idl::Command c = command(d, state.drone_id, idl::CommandMode::kVelocity, state.stamp_ns);
    c.z_m = d.hold_z_m;
    out->commands.push_back(c);
  }
}

void AvoidService::on_depth(const idl::DepthFrame& frame, AvoidOutput* out) {
  Drone& d = drone(frame.drone_id);
  if (d.standby &&
      (frame.drone_stamp_ns < d.foreign_last_ns || !d.flying || d.silenced || d.landing_sent)) {
    // The drone's clock went back (a new simulation, a reboot), or nobody should be
    // commanding it now: silence is only counted while the other one should be flying it.
    d.foreign_last_ns = frame.drone_stamp_ns;
  }
  if (d.standby && frame.drone_stamp_ns - d.foreign_last_ns > takeover_after_ns_) {
    d.standby = false;
    d.foreign_reported = false;
    ++d.stats.takeovers;
    out->warnings.push_back("drone " + std::to_string(frame.drone_id) +
                            ": the other avoidance participant went silent: taking over");
  }
  if (!d.standby) {
    on_depth_active(d, frame, out);
    return;
  }
  // Standing by: the core follows the frames (so a takeover starts from its current state),
  // but nothing is sent.
  AvoidOutput discard;
  on_depth_active(d, frame, &discard);
}

void AvoidService::on_depth_active(Drone& d, const idl::DepthFrame& frame, AvoidOutput* out) {
  // The same frame again (a retransmission: the answer may have been lost): answer it again,
  // never decide twice (the core's history would advance).
  if (d.seen_frame && frame.seq == d.last_frame_seq &&
      frame.drone_stamp_ns == d.last_frame_stamp_ns) {
    out->commands.insert(out->commands.end(), d.last_answer.begin(), d.last_answer.end());
    return;
  }
  const std::size_t before = out->commands.size();
  decide(frame, out);
  if (config_.ack_every_frame && out->commands.size() == before) {
    out->commands.push_back(
        command(d, frame.drone_id, idl::CommandMode::kIdle, frame.drone_stamp_ns));
  }
  d.last_frame_seq = frame.seq;
  d.last_frame_stamp_ns = frame.drone_stamp_ns;
  d.last_answer.assign(out->commands.begin() + static_cast<std::ptrdiff_t>(before),
                       out->commands.end());
}

bool AvoidService::ready_to_land(Drone& d, std::uint64_t now_ns) const {
  if (config_.policy != Policy::kTofpilot) return true;
  if (d.land_due_ns == 0) d.land_due_ns = now_ns;
  const auto waited_s = static_cast<double>(now_ns - d.land_due_ns) * 1e-9;
  d.tofpilot.prepare_landing();
  return waited_s >= config_.land_clear_wait_s || d.tofpilot.landing_ready();
}

void AvoidService::decide(const idl::DepthFrame& frame, AvoidOutput* out) {
  Drone& d = drone(frame.drone_id);
  d.last_frame_ns = frame.drone_stamp_ns;
  d.seen_frame = true;
  // The app runs only on new frames and only while flying (paper_policy.md section 10).
  if (!d.flying || d.silenced || d.landing_sent) return;
  if (d.holding) {
    d.holding = false;
    out->warnings.push_back("drone " + std::to_string(frame.drone_id) +
                            ": depth frames are back: flying on");
  }
  const auto now_ms = static_cast<std::uint32_t>(frame.drone_stamp_ns / 1'000'000u);
  const onboard::SupervisorAction action =
      d.supervisor.update(now_ms, d.battery_v, d.flying, /*charging=*/false);
  if (action == onboard::SupervisorAction::kLand && ready_to_land(d, frame.drone_stamp_ns)) {
    out->commands.push_back(
        command(d, frame.drone_id, idl::CommandMode::kLand, frame.drone_stamp_ns));
    d.landing_sent = true;
    return;
  }
  // Landing, but not ready (not onto a lamp's base or beside a leg, not at speed): the
  // tofpilot policy flies on until it has stopped where nothing it remembers is near.
  if (action != onboard::SupervisorAction::kFly && action != onboard::SupervisorAction::kLand) {
    return;
  }
  idl::Command c = command(d, frame.drone_id, idl::CommandMode::kVelocity, frame.drone_stamp_ns);
  idl::AvoidanceDecision m{};
  m.drone_id = frame.drone_id;
  m.frame_seq = frame.seq;
  m.stamp_ns = frame.drone_stamp_ns;
  ++d.stats.frames;
  if (config_.policy == Policy::kTofpilot) {
    decide_tofpilot(d, frame, &c, &m);
  } else {
    decide_paper(d, frame, &c, &m);
  }
  if (!config_.steering) c.yaw_rate_dps = 0.0f;
  if (apply_swarm_guard(frame, &c)) ++d.stats.guard_frames;
  if (config_.swarm.enabled && flies_blind(frame.drone_id)) {
    ++d.stats.blind_frames;
    if (!d.blind_reported) {
      d.blind_reported = true;
      const auto self = neighbours_.find(frame.drone_id);
      out->warnings.push_back(
          "drone " + std::to_string(frame.drone_id) +
          ": flies in a swarm without a shared position frame (its position is " +
          std::string(idl::to_string(self->second.frame)) +
          " or another drone's is not world): the swarm guard cannot keep it apart; fly "
          "swarms with absolute positioning (Lighthouse, UWB, motion capture)");
    }
  }
  d.hold_z_m = c.z_m;
  out->commands.push_back(c);
  m.sp_vx_mps = c.vx_mps;
  m.sp_vy_mps = c.vy_mps;
  m.sp_z_m = c.z_m;
  m.sp_yaw_rate_dps = c.yaw_rate_dps;
  out->decisions.push_back(m);
}

void AvoidService::decide_paper(Drone& d, const idl::DepthFrame& frame, idl::Command* c,
                                idl::AvoidanceDecision* m) {
  onboard::FrameDecision decision;
  d.core.step(to_core_frame(frame), &decision);
  ++d.stats.branch_frames[static_cast<std::size_t>(decision.command.branch)];
  if (decision.command.dead_end) ++d.stats.dead_end_frames;
  c->vx_mps = decision.setpoint.vx_mps;
  c->vy_mps = decision.setpoint.vy_mps;
  c->yaw_rate_dps = decision.setpoint.yaw_rate_dps;
  c->z_m = decision.setpoint.z_m;
  m->branch = static_cast<idl::DecisionBranch>(decision.command.branch);
  m->group_count = decision.features.group_count;
  m->has_target = decision.features.has_target;
  m->dead_end = decision.command.dead_end;
  if (decision.features.has_target) {
    const onboard::ZoneGroup& t = decision.features.target;
    m->target_pixels = t.pixel_count;
    m->target_top_row = t.top_row;
    m->target_bottom_row = t.bottom_row;
    m->target_left_col = t.left_col;
    m->target_right_col = t.right_col;
    m->target_min_distance_mm = t.min_distance_mm;
    m->target_mean_row = t.mean_row;
    m->target_mean_col = t.mean_col;
  }
  m->cmd_vx = decision.command.vx;
  m->cmd_vz = decision.command.vz;
  m->cmd_turn_raw = decision.command.turn_raw;
  m->cmd_turn_out = decision.command.turn_out;
}

void AvoidService::decide_tofpilot(Drone& d, const idl::DepthFrame& frame, idl::Command* c,
                                   idl::AvoidanceDecision* m) {
  onboard::TofpilotDecision decision;
  d.tofpilot.decide(to_core_frame(frame), d.motion, &decision);
  c->vx_mps = decision.setpoint.vx_mps;
  c->vy_mps = decision.setpoint.vy_mps;
  c->yaw_rate_dps = decision.setpoint.yaw_rate_dps;
  c->z_m = decision.setpoint.z_m;
  // The decision message's tree fields mean nothing here; the free distance ahead and the
  // chosen heading go where the paper's target distance and turn do.
  const float ahead_mm = decision.free_m[6] * 1000.0f;
  m->has_target = decision.free_m[6] < d.tofpilot.params().lookahead_m;
  m->target_min_distance_mm = static_cast<std::int16_t>(ahead_mm < 32767.0f ? ahead_mm : 32767.0f);
  m->dead_end = decision.turning_on_spot;
  m->cmd_vx = d.tofpilot.params().max_vx_mps > 0.0f
                  ? decision.speed_limit_mps / d.tofpilot.params().max_vx_mps
                  : 0.0f;
  m->cmd_turn_raw = static_cast<float>(decision.chosen);
  m->cmd_turn_out = static_cast<float>(decision.chosen);
}

void AvoidService::on_command(const idl::Command& command, AvoidOutput* out) {
  Drone& d = drone(command.drone_id);
  if (command.source_id == config_.source_id) {
    if (command.sender == config_.sender) return;  // our own, echoed by the topic
    // Another avoidance participant commands this drone: one of us stands by.
    const std::string who = "drone " + std::to_string(command.drone_id) + ": ";
    char sender[16];
    std::snprintf(sender, sizeof sender, "%08x", command.sender);
    d.foreign_last_ns = command.stamp_ns;
    if (d.standby) return;
    // Who keeps flying, decided at first contact: one that has not commanded this drone yet
    // yields; otherwise the one that has sent clearly more commands, and between two about
    // equal (they started together; each hears the other a frame late) the lower sender id.
    constexpr std::uint32_t kSameAge = 3;
    // Each side judges at a different moment, so near the threshold both may decide to keep
    // flying. If the other still commands this long after first contact, it did not stand
    // by: then the clearly older one keeps (the newcomer may not hear it yet: discovery is
    // not symmetric), and between two of about the same age the lower sender id.
    constexpr std::uint64_t kPersistNs = 500'000'000;
    constexpr std::uint32_t kClearlyOlder = 30;  // frames: 2 s at 15 Hz, far above one's lag
    // Still both after this long: the other cannot hear us (a one-way link). The lower
    // sender id keeps, whatever the ages, so that one controller remains.
    constexpr std::uint64_t kDeafNs = 10'000'000'000;
    const std::uint32_t ours = d.seq;
    const std::uint32_t theirs = command.seq;
    const std::uint32_t gap = ours > theirs ? ours - theirs : theirs - ours;
    const bool lower_id_theirs = command.sender < config_.sender;
    bool they_lead = false;
    if (!d.foreign_reported) {
      they_lead = ours == 0 || (gap <= kSameAge ? lower_id_theirs : theirs > ours);
      d.conflict_since_ns = command.stamp_ns;
    } else if (command.stamp_ns > d.conflict_since_ns + kDeafNs) {
      they_lead = lower_id_theirs;
    } else if (command.stamp_ns > d.conflict_since_ns + kPersistNs) {
      they_lead = gap > kClearlyOlder ? theirs > ours : lower_id_theirs;
    }
    if (they_lead) {
      d.standby = true;
      d.foreign_reported = true;
      ++d.stats.standby_episodes;
      out->warnings.push_back(who + "another avoidance participant (sender " + sender +
                              ") commands it: standing by, taking over if it goes silent");
    } else if (!d.foreign_reported) {
      d.foreign_reported = true;
      out->warnings.push_back(who + "another avoidance participant (sender " + sender +
                              ") tried to command it: it stands by, this one keeps flying");
    }
    return;
  }
  switch (command.mode) {
    case idl::CommandMode::kTakeOff:
      // A new flight: the core starts as right after take-off.
      d.core.reset();
      d.tofpilot.reset();
      d.supervisor.reset();
      d.silenced = false;
      d.landing_sent = false;
      d.land_due_ns = 0;
      d.holding = false;
      d.takeoff_sent = true;
      break;
    case idl::CommandMode::kLand:
    case idl::CommandMode::kEmergencyStop: d.silenced = true; break;
    case idl::CommandMode::kResetEmergencyStop:  // silent still: the next flight is a take-off
    case idl::CommandMode::kIdle:
    case idl::CommandMode::kVelocity:
      break;  // someone else flying it: reported by the participant, not obeyed here
  }
}

}  // namespace tofpilot::avoid
