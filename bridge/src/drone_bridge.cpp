// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/bridge/drone_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

#include "tofpilot/host/format.hpp"

namespace tofpilot::bridge {

namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t steady_ns(Clock::time_point t) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count());
}

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string fixed1(double v) { return host::fixed(v, 1); }

float wrap_deg(double d) {
  while (d > 180.0) d -= 360.0;
  while (d <= -180.0) d += 360.0;
  return static_cast<float>(d);
}

}  // namespace

DroneBridge::DroneBridge(DroneEntry entry, std::unique_ptr<Link> link, TocCache* cache,
                         Outputs outputs)
    : entry_(std::move(entry)),
      link_(std::move(link)),
      client_(*link_,
              [&] {
                CrazyflieClient::Options o;
                o.cache = cache;
                o.state_period_ms = entry_.settings.state_period_ms;
                return o;
              }()),
      out_(std::move(outputs)) {}

void DroneBridge::on_command(const idl::Command& command) {
  if (command.mode == idl::CommandMode::kEmergencyStop ||
      (command.mode == idl::CommandMode::kResetEmergencyStop &&
       command.source_id == idl::command_source::kGround)) {
    // In arrival order, so that a reset never overtakes a newer stop; bounded, and a full
    // queue drops its oldest entry, never the stop just received.
    std::lock_guard<std::mutex> lock(estop_mutex_);
    if (estop_queue_.empty() || estop_queue_.back() != command.mode) {
      estop_queue_.push_back(command.mode);
    }
    if (estop_queue_.size() > 8) estop_queue_.pop_front();
    return;
  }
  if (command.mode == idl::CommandMode::kResetEmergencyStop) return;  // not the ground's
  std::lock_guard<std::mutex> lock(mutex_);
  if (inbox_.size() >= 64) inbox_.pop_front();  // a stuck drone thread must not grow this
  inbox_.push_back(command);
}

void DroneBridge::event(const std::string& text) {
  if (out_.event)
    out_.event("drone " + std::to_string(entry_.id) + " (" + entry_.uri + "): " + text);
}

void DroneBridge::try_connect(Clock::time_point now) {
  if (now < next_connect_) return;
  next_connect_ = now + seconds(entry_.settings.reconnect_every_s);
  const idl::LinkState before = state_;
  if (client_.connect()) {
    state_ = idl::LinkState::kConnected;
    const auto& c = client_.counters();
    if (was_connected_) {
      ++reconnects_;
      event("back: reconnected, log blocks rebuilt");
    } else {
      event("connected: protocol " + std::to_string(client_.protocol().version) + ", " +
            std::to_string(client_.log_toc().items.size()) + " log and " +
            std::to_string(client_.param_toc().items.size()) + " param variables (" +
            std::to_string(c.toc_cache_hits) + " TOC(s) from the cache)");
    }
    was_connected_ = true;
    frame_ = judge_frame();
    next_setpoint_ = Clock::now();
    last_telemetry_ = Clock::now();  // the blocks must deliver from now on
    return;
  }
  state_ = was_connected_ ? idl::LinkState::kUnreachable : idl::LinkState::kConnecting;
  if (before == idl::LinkState::kConnected || !reported_absent_) {
    event(client_.error() + "; retrying every " + fixed1(entry_.settings.reconnect_every_s) + " s");
    reported_absent_ = true;
  }
}

namespace {

bool is_up(idl::FlightMode m) {
  return m == idl::FlightMode::kFlying || m == idl::FlightMode::kTakingOff ||
         m == idl::FlightMode::kLanding;
}

}  // namespace

idl::PositionFrame DroneBridge::judge_frame() {
  const std::string& p = entry_.settings.positioning;
  if (p == "world") return idl::PositionFrame::kWorld;
  if (p == "odometry") return idl::PositionFrame::kOdometry;
  const auto on = [&](std::string_view deck) {
    const auto v = client_.get_param(deck);
    return v && *v != 0.0;
  };
  if (on("deck.bcLighthouse4") || on("deck.bcLoco")) return idl::PositionFrame::kWorld;
  if (on("deck.bcFlow2")) return idl::PositionFrame::kOdometry;
  return idl::PositionFrame::kUnknown;
}

void DroneBridge::apply_estop(Clock::time_point now) {
  const bool up = state_ == idl::LinkState::kConnected;
  std::deque<idl::CommandMode> requests;
  {
    std::lock_guard<std::mutex> lock(estop_mutex_);
    requests.swap(estop_queue_);
  }
  for (const idl::CommandMode mode : requests) {
    if (mode == idl::CommandMode::kEmergencyStop) {
      if (!estop_latched_) event("emergency stop: latched until the ground resets it");
      estop_latched_ = true;
      refusal_reported_ = false;
      grounded_ = true;
      streaming_ = false;
      holding_ = false;
      next_estop_ = now;  // send now
      continue;
    }
    if (!estop_latched_) continue;  // a reset with nothing to reset
    // On the floor only, by the drone's own recent telemetry: not while it still falls.
    const bool fresh = now - last_telemetry_ < std::chrono::milliseconds(500);
    if (!fresh || is_up(last_mode_) || reported_z_m_ > 0.1f) {
      event("emergency stop reset refused: the drone " +
            (fresh ? "reports " + std::string(idl::to_string(last_mode_)) + " at " +
                         fixed1(static_cast<double>(reported_z_m_)) + " m"
                   : std::string("has sent no telemetry for 0.5 s")));
      continue;
    }
    estop_latched_ = false;
    event("emergency stop reset by the ground (a Crazyflie stays locked until rebooted)");
  }
  if (estop_latched_ && up && now >= next_estop_ && (is_up(last_mode_) || next_estop_ == now)) {
    // Three times: on UDP nothing repeats a lost packet for us; again every 100 ms for as
    // long as the drone's own telemetry says it is still up.
    for (int i = 0; i < 3; ++i) client_.emergency_stop();
    next_estop_ = now + std::chrono::milliseconds(100);
  }
}

void DroneBridge::apply_commands(Clock::time_point now) {
  apply_estop(now);
  std::deque<idl::Command> in;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    in.swap(inbox_);
  }
  const bool up = state_ == idl::LinkState::kConnected;
  for (const idl::Command& c : in) {
    if (estop_latched_ && c.mode != idl::CommandMode::kIdle) {
      if (!refusal_reported_) {
        event(std::string(idl::to_string(c.mode)) +
              " refused: the emergency stop is latched (tofpilot ground reset)");
        refusal_reported_ = true;
      }
      continue;
    }
    switch (c.mode) {
      case idl::CommandMode::kIdle: break;
      case idl::CommandMode::kVelocity:
        // After a land or a stop, setpoints still on their way must not pull it back up.
        if (grounded_) break;
        if (holding_) event("commands are back: flying on");
        holding_ = false;
        streaming_ = true;
        setpoint_ = c;
        last_command_ = now;
        break;
      case idl::CommandMode::kTakeOff: {
        grounded_ = false;
        streaming_ = false;
        holding_ = false;
        const float z = c.z_m > 0.0f ? c.z_m : 0.6f;
        if (up) {
          client_.notify_setpoint_stop();
          client_.take_off(z, static_cast<float>(entry_.settings.takeoff_duration_s));
        }
        event(std::string(up ? "" : "(unreachable) ") + "take-off to " +
              fixed1(static_cast<double>(z)) + " m");
        break;
      }
      case idl::CommandMode::kLand:
        grounded_ = true;
        streaming_ = false;
        holding_ = false;
        if (up) {
          client_.notify_setpoint_stop();
          client_.land(0.0f, static_cast<float>(entry_.settings.land_duration_s));
        }
        event(std::string(up ? "" : "(unreachable) ") + "land");
        break;
      case idl::CommandMode::kEmergencyStop:
      case idl::CommandMode::kResetEmergencyStop: break;  // never queued (on_command)
    }
  }
}

void DroneBridge::stream(Clock::time_point now) {
  if (now < next_setpoint_) return;
  next_setpoint_ = std::max(next_setpoint_ + seconds(1.0 / entry_.settings.setpoint_hz), now);
  if (!streaming_ || state_ != idl::LinkState::kConnected) return;
  const DroneSettings& s = entry_.settings;
  const double silent_s = std::chrono::duration<double>(now - last_command_).count();
  if (s.land_after_s > 0.0 && silent_s >= s.land_after_s) {
    streaming_ = false;
    holding_ = false;
    grounded_ = true;
    client_.notify_setpoint_stop();
    client_.land(0.0f, static_cast<float>(s.land_duration_s));
    event("no command for " + fixed1(s.land_after_s) + " s: landing");
    return;
  }
  if (s.hold_after_s <= 0.0) {
    // No hold configured: stop streaming and leave the rest to the drone's own watchdog.
    if (silent_s >= 0.1) streaming_ = false;
    if (streaming_)
      client_.hover(setpoint_.vx_mps, setpoint_.vy_mps, setpoint_.yaw_rate_dps, setpoint_.z_m);
    return;
  }
  if (silent_s >= s.hold_after_s) {
    if (!holding_) {
      holding_ = true;
      event("no command for " + fixed1(s.hold_after_s) + " s: holding position");
    }
    client_.hover(0.0f, 0.0f, 0.0f, setpoint_.z_m);  // never the stale velocity
    return;
  }
  client_.hover(setpoint_.vx_mps, setpoint_.vy_mps, setpoint_.yaw_rate_dps, setpoint_.z_m);
}

void DroneBridge::publish_telemetry(const CrazyflieTelemetry& t) {
  last_telemetry_ = Clock::now();
  if (!out_.state) return;
  const double yaw0 = entry_.yaw_deg * std::numbers::pi / 180.0;
  const double c0 = std::cos(yaw0), s0 = std::sin(yaw0);
  idl::DroneState s{};
  s.drone_id = entry_.id;
  s.seq = ++state_seq_;
  s.stamp_ns = t.drone_ms * 1'000'000u;
  // The drone's frame (origin where it booted) into the world's.
  const auto px = static_cast<double>(t.position_m[0]);
  const auto py = static_cast<double>(t.position_m[1]);
  const auto vx = static_cast<double>(t.velocity_mps[0]);
  const auto vy = static_cast<double>(t.velocity_mps[1]);
  const double wvx = c0 * vx - s0 * vy, wvy = s0 * vx + c0 * vy;
  s.position_m = {static_cast<float>(entry_.x_m + c0 * px - s0 * py),
                  static_cast<float>(entry_.y_m + s0 * px + c0 * py), t.position_m[2]};
  s.velocity_mps = {static_cast<float>(wvx), static_cast<float>(wvy), t.velocity_mps[2]};
  s.roll_deg = t.roll_deg;
  s.pitch_deg = t.pitch_deg;
  s.yaw_deg = wrap_deg(static_cast<double>(t.yaw_deg) + entry_.yaw_deg);
  const double yaw = static_cast<double>(s.yaw_deg) * std::numbers::pi / 180.0;
  s.body_velocity_mps = {static_cast<float>(std::cos(yaw) * wvx + std::sin(yaw) * wvy),
                         static_cast<float>(-std::sin(yaw) * wvx + std::cos(yaw) * wvy),
                         t.velocity_mps[2]};
  s.battery_v = t.battery_v;
  s.battery_state = static_cast<idl::BatteryState>(std::clamp<int>(t.pm_state, 0, 4));
  if (t.flight_mode && *t.flight_mode < idl::enum_count<idl::FlightMode>()) {
    s.flight_mode = static_cast<idl::FlightMode>(*t.flight_mode);
  } else if ((t.supervisor_info & (1u << 7)) != 0) {
    s.flight_mode = idl::FlightMode::kCrashed;
  } else if ((t.supervisor_info & (1u << 6)) != 0) {
    s.flight_mode = idl::FlightMode::kStopped;  // locked: an emergency stop, until a reboot
  } else if ((t.supervisor_info & (1u << 4)) != 0) {
    s.flight_mode = idl::FlightMode::kFlying;
  } else {
    s.flight_mode = idl::FlightMode::kLanded;
  }
  last_mode_ = s.flight_mode;
  reported_z_m_ = s.position_m[2];
  s.position_frame = frame_;
  out_.state(s);
}

void DroneBridge::publish_frame(const protocol::TofFrameData& f) {
  if (!out_.depth) return;
  idl::DepthFrame d{};
  d.drone_id = entry_.id;
  d.sensor = static_cast<idl::Sensor>(f.sensor);
  d.resolution = f.resolution;
  d.seq = ++depth_seq_;
  d.drone_stamp_ns = static_cast<std::uint64_t>(f.drone_ms) * 1'000'000u;
  d.host_stamp_ns = steady_ns(Clock::now());
  d.distance_mm = f.distance_mm;
  d.status = f.status;
  d.nb_target = f.nb_target;
  out_.depth(d);
}

void DroneBridge::publish_link(Clock::time_point now) {
  if (now < next_link_) return;
  next_link_ = now + std::chrono::seconds(1);
  const LinkCounters c = link_->counters();
  const double dt = last_rate_time_ == Clock::time_point{}
                        ? 0.0
                        : std::chrono::duration<double>(now - last_rate_time_).count();
  const auto d_sent = c.packets_sent - last_counters_.packets_sent;
  const auto d_lost = c.acks_lost - last_counters_.acks_lost;
  const auto d_recv = c.packets_received - last_counters_.packets_received;
  idl::LinkStatus s{};
  s.drone_id = entry_.id;
  s.link_kind =
      link_->uri().kind == LinkUri::Kind::kRadio ? idl::LinkKind::kRadio : idl::LinkKind::kUdp;
  s.seq = ++link_seq_;
  s.stamp_ns = steady_ns(now);
  s.tx_packets = static_cast<std::uint32_t>(c.packets_sent);
  s.rx_packets = static_cast<std::uint32_t>(c.packets_received);
  s.lost_packets = static_cast<std::uint32_t>(c.acks_lost);
  if (dt > 0.0) {
    s.tx_rate_hz = static_cast<float>(static_cast<double>(d_sent) / dt);
    s.rx_rate_hz = static_cast<float>(static_cast<double>(d_recv) / dt);
  }
  if (d_sent + d_lost > 0) {
    s.loss_pct = static_cast<float>(100.0 * static_cast<double>(d_lost) /
                                    static_cast<double>(d_sent + d_lost));
  }
  const bool heard = state_ == idl::LinkState::kConnected && d_recv > 0;
  if (!round_trips_ms_.empty()) {
    std::vector<double> rtt;
    for (const auto& r : round_trips_ms_) rtt.push_back(r.second);
    std::nth_element(rtt.begin(), rtt.begin() + static_cast<std::ptrdiff_t>(rtt.size() / 2),
                     rtt.end());
    s.latency_ms = static_cast<float>(rtt[rtt.size() / 2]);
  }
  s.quality_pct = heard ? static_cast<std::uint8_t>(std::lround(100.0f - s.loss_pct)) : 0;
  s.link_state = state_;
  s.protocol_version = state_ == idl::LinkState::kConnected ? client_.protocol().version : 0;
  s.reconnects = reconnects_;
  s.bad_packets = static_cast<std::uint32_t>(c.bad_packets + client_.counters().bad_log_data);
  s.unknown_packets = static_cast<std::uint32_t>(client_.counters().unknown_packets);
  s.toc_crc_mismatches = static_cast<std::uint32_t>(client_.counters().toc_crc_mismatches);
  s.unknown_log_blocks = static_cast<std::uint32_t>(client_.counters().unknown_log_blocks);
  const auto& tof = client_.tof_counters();
  s.tof_frames = static_cast<std::uint32_t>(tof.frames);
  s.tof_frames_lost = static_cast<std::uint32_t>(tof.frames_lost);
  s.tof_chunks_bad =
      static_cast<std::uint32_t>(tof.chunks_bad + tof.chunks_duplicate + tof.chunks_stale);
  if (const auto offset = client_.clock().offset_ns()) s.clock_offset_ns = *offset;
  last_counters_ = c;
  last_rate_time_ = now;
  if (out_.link) out_.link(s);
}

void DroneBridge::run(const std::atomic<bool>& stop) {
  while (!stop) {
    auto now = Clock::now();
    if (state_ != idl::LinkState::kConnected) {
      try_connect(now);
      apply_commands(Clock::now());  // take-offs etc. are reported, not kept for later
      publish_link(Clock::now());
      if (state_ != idl::LinkState::kConnected) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      continue;
    }
    const auto wait =
        std::clamp(next_setpoint_ - now, Clock::duration::zero(),
                   std::chrono::duration_cast<Clock::duration>(std::chrono::milliseconds(20)));
    client_.poll(std::chrono::duration_cast<std::chrono::milliseconds>(wait));
    if (auto t = client_.take_telemetry()) publish_telemetry(*t);
    for (const protocol::TofFrameData& f : client_.take_frames()) publish_frame(f);
    now = Clock::now();
    const auto heard = link_->last_heard();
    const double silent_s = heard ? std::chrono::duration<double>(now - *heard).count() : 1e9;
    const double no_telemetry_s = std::chrono::duration<double>(now - last_telemetry_).count();
    if (silent_s >= entry_.settings.unreachable_after_s) {
      state_ = idl::LinkState::kUnreachable;
      next_connect_ = now;
      event("unreachable: nothing heard for " + fixed1(silent_s) + " s");
      continue;
    }
    if (no_telemetry_s >= 0.5) {
      // Heard, but the log blocks stopped (the drone's link watchdog deleted them).
      state_ = idl::LinkState::kUnreachable;
      next_connect_ = now;
      event("telemetry stopped: rebuilding the log blocks");
      continue;
    }
    apply_commands(now);
    stream(now);
    // Link latency: a timed echo four times a second (LinkStatus.latency_ms, the median).
    for (double ms : client_.take_round_trips_ms()) round_trips_ms_.emplace_back(now, ms);
    while (!round_trips_ms_.empty() &&
           now - round_trips_ms_.front().first > std::chrono::seconds(1)) {
      round_trips_ms_.pop_front();
    }
    if (now >= next_echo_) {
      client_.send_echo();
      next_echo_ = now + std::chrono::milliseconds(250);
    }
    // Not flying it: keep the link alive anyway, or the drone's link watchdog deletes the log
    // blocks after 1 s (crtp.md §7). A null packet; a radio link's polling does the same.
    if (!streaming_ && now - last_keepalive_ >= std::chrono::milliseconds(100)) {
      protocol::CrtpPacket null;
      null.port = 15;
      null.channel = 3;
      link_->send(null);
      last_keepalive_ = now;
    }
    publish_link(now);
  }
  if (streaming_ && state_ == idl::LinkState::kConnected) {
    client_.notify_setpoint_stop();
    client_.land(0.0f, static_cast<float>(entry_.settings.land_duration_s));
    event("bridge stopping: landing");
  }
}

}  // namespace tofpilot::bridge
