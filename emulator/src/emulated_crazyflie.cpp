// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/emulator/emulated_crazyflie.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tofpilot::emulator {

using protocol::CrtpPacket;
using protocol::CrtpPort;

namespace {

constexpr std::uint8_t port_of(CrtpPort p) noexcept { return static_cast<std::uint8_t>(p); }
constexpr std::uint16_t kSimulatorSource = 2;
constexpr std::size_t kMaxBlocks = 16;
constexpr std::size_t kMaxOps = 128;

// Log variables, by TOC id (crtp.md §9), and our app's three.
enum LogVar : std::uint16_t {
  kX,
  kY,
  kZ,
  kVx,
  kVy,
  kVz,
  kRoll,
  kPitch,
  kYaw,
  kVbat,
  kVbatMv,
  kPmState,
  kSupervisorInfo,
  kRssi,
  kFlightMode,
  kBodyVx,
  kBodyVy,
};

struct TocEntry {
  std::uint8_t type;
  const char* group;
  const char* name;
};

constexpr TocEntry kLogEntries[] = {
    {7, "stateEstimate", "x"},     {7, "stateEstimate", "y"},
    {7, "stateEstimate", "z"},     {7, "stateEstimate", "vx"},
    {7, "stateEstimate", "vy"},    {7, "stateEstimate", "vz"},
    {7, "stateEstimate", "roll"},  {7, "stateEstimate", "pitch"},
    {7, "stateEstimate", "yaw"},   {7, "pm", "vbat"},
    {2, "pm", "vbatMV"},           {4, "pm", "state"},
    {2, "supervisor", "info"},     {1, "radio", "rssi"},
    {1, "tofpilot", "flightMode"}, {7, "tofpilot", "bodyVx"},
    {7, "tofpilot", "bodyVy"},
};

enum ParamId : std::uint16_t {
  kEnHighLevel,
  kStreamTof,
  kLowVoltage,
  kRevision,
  kEstimator,
  kDeckFlow2,
  kDeckLighthouse4
};
constexpr TocEntry kParamEntries[] = {
    {0x08, "commander", "enHighLevel"},
    {0x08, "tofpilot", "streamTof"},
    {0x06, "pm", "lowVoltage"},
    {0x40 | 0x0A, "firmware", "revision0"},  // read-only
    {0x08, "stabilizer", "estimator"},
    // Deck presence (read-only, crazyflie_names.md): the flow deck always; the Lighthouse deck
    // when the simulated drone has absolute positioning (its state is in the world frame).
    {0x40 | 0x08, "deck", "bcFlow2"},
    {0x40 | 0x08, "deck", "bcLighthouse4"},
};

// CRC-32 (IEEE) over every entry's type, group and name: any change gives another TOC id.
std::uint32_t toc_crc(const protocol::Toc& toc) {
  std::uint32_t crc = 0xFFFFFFFFu;
  auto feed = [&](std::uint8_t b) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  };
  for (const protocol::TocItem& i : toc.items) {
    feed(i.type);
    for (char c : i.group) feed(static_cast<std::uint8_t>(c));
    feed(0);
    for (char c : i.name) feed(static_cast<std::uint8_t>(c));
    feed(0);
  }
  return ~crc;
}

template <std::size_t N>
protocol::Toc make_toc(CrtpPort port, const TocEntry (&entries)[N]) {
  protocol::Toc toc;
  toc.port = port_of(port);
  for (std::size_t i = 0; i < N; ++i) {
    toc.items.push_back(
        {static_cast<std::uint16_t>(i), entries[i].type, entries[i].group, entries[i].name});
  }
  toc.crc = toc_crc(toc);
  return toc;
}

CrtpPacket reply(CrtpPort port, std::uint8_t channel, std::initializer_list<std::uint8_t> bytes) {
  CrtpPacket p;
  p.port = port_of(port);
  p.channel = channel;
  for (std::uint8_t b : bytes) p.payload[p.size++] = b;
  return p;
}

}  // namespace

EmulatedCrazyflie::EmulatedCrazyflie(std::uint16_t drone_id, EmulatedCrazyflieConfig config)
    : drone_id_(drone_id),
      config_(std::move(config)),
      log_toc_(make_toc(CrtpPort::kLog, kLogEntries)),
      param_toc_(make_toc(CrtpPort::kParam, kParamEntries)) {
  params_ = {1.0, config_.stream_tof ? 1.0 : 0.0, 3.2, 0x7051, 2.0, 1.0, 0.0};
  state_.drone_id = drone_id;
}

void EmulatedCrazyflie::send(const CrtpPacket& p) {
  outbox_.push_back(p);
  ++counters_.packets_out;
}

std::size_t EmulatedCrazyflie::active_log_blocks() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(blocks_.begin(), blocks_.end(), [](const Block& b) { return b.exists; }));
}

std::size_t EmulatedCrazyflie::ops_in_use() const noexcept {
  std::size_t n = 0;
  for (const Block& b : blocks_) n += b.ops.size();
  return n;
}

std::optional<double> EmulatedCrazyflie::param(std::string_view full_name) const {
  const protocol::TocItem* i = param_toc_.find(full_name);
  if (i == nullptr) return std::nullopt;
  return param_value(i->id);
}

double EmulatedCrazyflie::param_value(std::uint16_t id) const noexcept {
  if (id == kDeckLighthouse4) return state_.position_frame == idl::PositionFrame::kWorld ? 1 : 0;
  return params_[id];
}

idl::Command EmulatedCrazyflie::command(idl::CommandMode mode, std::uint64_t now_ns) const {
  idl::Command c{};
  c.drone_id = drone_id_;
  c.mode = mode;
  c.source_id = kSimulatorSource;
  c.stamp_ns = now_ns;
  return c;
}

void EmulatedCrazyflie::on_packet(const CrtpPacket& p, std::uint64_t now_ns,
                                  std::vector<idl::Command>* commands) {
  ++counters_.packets_in;
  last_heard_ns_ = now_ns;
  if (p.is_null()) return;
  switch (static_cast<CrtpPort>(p.port)) {
    case CrtpPort::kPlatform:
      if (p.channel == 1) {
        on_platform(p);
        return;
      }
      break;
    case CrtpPort::kLog:
      if (p.channel == 0) {
        on_toc(p, log_toc_, true);
        return;
      }
      if (p.channel == 1) {
        on_log_control(p);
        return;
      }
      break;
    case CrtpPort::kParam:
      if (p.channel == 0) {
        on_toc(p, param_toc_, false);
        return;
      }
      on_param(p);
      return;
    case CrtpPort::kSetpoint: on_setpoint(p, now_ns, commands); return;
    case CrtpPort::kHighLevel: on_high_level(p, now_ns, commands); return;
    case CrtpPort::kSupervisor:
      if (config_.protocol_version >= 12 && p.channel == 1 && p.size >= 1 && p.payload[0] == 0x03) {
        emergency_stop(now_ns, commands);
        return;
      }
      break;
    case CrtpPort::kLocalization:
      if (config_.protocol_version < 12 && p.channel == 1 && p.size >= 1 && p.payload[0] == 3) {
        emergency_stop(now_ns, commands);
        return;
      }
      break;
    case CrtpPort::kLink:
      if (p.channel == 0) {  // echo
        send(p);
        return;
      }
      break;
    default: break;
  }
  ++counters_.unknown;
}

void EmulatedCrazyflie::on_platform(const CrtpPacket& p) {
  if (p.size < 1) {
    ++counters_.unknown;
    return;
  }
  switch (p.payload[0]) {
    case 0: send(reply(CrtpPort::kPlatform, 1, {0, config_.protocol_version})); return;
    case 1:
    case 2: {
      CrtpPacket r = reply(CrtpPort::kPlatform, 1, {p.payload[0]});
      const std::string text = p.payload[0] == 1 ? config_.firmware : std::string("CF2.1");
      for (char c : text) {
        if (r.size < protocol::kCrtpMaxPayload) r.payload[r.size++] = static_cast<std::uint8_t>(c);
      }
      send(r);
      return;
    }
    default: ++counters_.unknown;
  }
}

void EmulatedCrazyflie::on_toc(const CrtpPacket& p, const protocol::Toc& toc, bool is_log) {
  const auto port = static_cast<CrtpPort>(toc.port);
  if (p.size >= 1 && p.payload[0] == protocol::kTocGetInfoV2) {
    CrtpPacket r = reply(port, 0, {protocol::kTocGetInfoV2});
    protocol::append_le<std::uint16_t>(&r, static_cast<std::uint16_t>(toc.items.size()));
    protocol::append_le<std::uint32_t>(&r, toc.crc);
    if (is_log) {
      protocol::append_le<std::uint8_t>(&r, static_cast<std::uint8_t>(kMaxBlocks));
      protocol::append_le<std::uint8_t>(&r, static_cast<std::uint8_t>(kMaxOps));
    }
    send(r);
    return;
  }
  if (p.size >= 3 && p.payload[0] == protocol::kTocGetItemV2) {
    std::uint16_t id = 0;
    std::memcpy(&id, p.payload.data() + 1, 2);
    if (id >= toc.items.size()) {
      send(reply(port, 0, {protocol::kTocGetItemV2}));  // out of range: a 1-byte reply
      return;
    }
    const protocol::TocItem& item = toc.items[id];
    CrtpPacket r = reply(port, 0, {protocol::kTocGetItemV2});
    protocol::append_le<std::uint16_t>(&r, id);
    protocol::append_le<std::uint8_t>(&r, item.type);
    for (char c : item.group) protocol::append_le<char>(&r, c);
    protocol::append_le<char>(&r, '\0');
    for (char c : item.name) protocol::append_le<char>(&r, c);
    protocol::append_le<char>(&r, '\0');
    send(r);
    return;
  }
  ++counters_.unknown;
}

void EmulatedCrazyflie::on_log_control(const CrtpPacket& p) {
  if (p.size < 1) {
    ++counters_.unknown;
    return;
  }
  const std::uint8_t cmd = p.payload[0];
  if (cmd == protocol::kLogReset) {
    for (Block& b : blocks_) b = Block{};
    send(reply(CrtpPort::kLog, 1, {cmd, 0, 0}));
    return;
  }
  if (p.size < 2) {
    ++counters_.unknown;
    return;
  }
  const std::uint8_t id = p.payload[1];
  Block& b = blocks_[id];
  auto answer = [&](std::uint8_t error) { send(reply(CrtpPort::kLog, 1, {cmd, id, error})); };
  switch (cmd) {
    case protocol::kLogCreateBlockV2:
    case protocol::kLogAppendBlockV2: {
      const bool create = cmd == protocol::kLogCreateBlockV2;
      if (create && b.exists) return answer(protocol::kErrExist);
      if (!create && !b.exists) return answer(protocol::kErrNoEnt);
      if (create && active_log_blocks() >= kMaxBlocks) return answer(protocol::kErrNoMem);
      std::vector<protocol::LogOp> ops = create ? std::vector<protocol::LogOp>{} : b.ops;
      std::size_t bytes = 0;
      for (const protocol::LogOp& op : ops) bytes += protocol::log_type_size(op.type);
      const std::size_t n = (p.size - 2u) / 3u;
      for (std::size_t i = 0; i < n; ++i) {
        protocol::LogOp op;
        op.type = static_cast<std::uint8_t>(p.payload[2 + 3 * i] & 0x0F);
        std::memcpy(&op.var_id, p.payload.data() + 3 + 3 * i, 2);
        if (op.var_id >= log_toc_.items.size() || protocol::log_type_size(op.type) == 0) {
          return answer(protocol::kErrNoEnt);
        }
        bytes += protocol::log_type_size(op.type);
        ops.push_back(op);
      }
      if (bytes > protocol::kLogMaxValueBytes) return answer(protocol::kErr2Big);
      if (ops_in_use() - (create ? 0 : b.ops.size()) + ops.size() > kMaxOps) {
        return answer(protocol::kErrNoMem);
      }
      b.exists = true;
      b.ops = std::move(ops);
      return answer(0);
    }
    case protocol::kLogStartBlock:
    case protocol::kLogStartBlockV2: {
      if (!b.exists) return answer(protocol::kErrNoEnt);
      std::uint64_t period_ms = 0;
      if (cmd == protocol::kLogStartBlock && p.size >= 3) {
        period_ms = 10u * p.payload[2];
      } else if (cmd == protocol::kLogStartBlockV2 && p.size >= 4) {
        std::uint16_t v = 0;
        std::memcpy(&v, p.payload.data() + 2, 2);
        period_ms = v;
      }
      if (period_ms == 0) return answer(protocol::kErrNoEnt);
      b.running = true;
      b.period_ns = period_ms * 1'000'000u;
      b.next_ns = 0;  // the first sample at the next tick
      return answer(0);
    }
    case protocol::kLogStopBlock:
      if (!b.exists) return answer(protocol::kErrNoEnt);
      b.running = false;
      return answer(0);
    case protocol::kLogDeleteBlock:
      if (!b.exists) return answer(protocol::kErrNoEnt);
      b = Block{};
      return answer(0);
    default: ++counters_.unknown;
  }
}

void EmulatedCrazyflie::on_param(const CrtpPacket& p) {
  if (p.size < 2 || (p.channel != 1 && p.channel != 2)) {
    ++counters_.unknown;
    return;
  }
  std::uint16_t id = 0;
  std::memcpy(&id, p.payload.data(), 2);
  if (id >= param_toc_.items.size()) {
    send(reply(
        CrtpPort::kParam, p.channel,
        {p.payload[0], p.payload[1], p.channel == 1 ? protocol::kErrNoEnt : std::uint8_t{2}}));
    return;
  }
  const std::uint8_t type = param_toc_.items[id].type;
  if (p.channel == 2) {
    if ((type & protocol::kParamReadOnly) != 0) return;  // the firmware does not answer
    const auto v = protocol::read_param_value(p.data(), 2, type);
    if (!v) {
      ++counters_.unknown;
      return;
    }
    params_[id] = *v;
    send(p);  // the echo
    return;
  }
  CrtpPacket r = reply(CrtpPort::kParam, 1, {p.payload[0], p.payload[1], 0});
  r.size = static_cast<std::uint8_t>(
      r.size + protocol::write_param_value(param_value(id), type,
                                           std::span<std::uint8_t>(r.payload).subspan(r.size)));
  send(r);
}

void EmulatedCrazyflie::on_setpoint(const CrtpPacket& p, std::uint64_t now_ns,
                                    std::vector<idl::Command>* commands) {
  if (p.size < 1) {
    ++counters_.unknown;
    return;
  }
  if (p.channel == 1) {  // meta commands
    if (p.payload[0] == 0) {
      crtp_priority_ = false;  // notify-setpoint-stop: the high-level commander may act again
      return;
    }
    ++counters_.unknown;
    return;
  }
  if (p.channel != 0) {
    ++counters_.unknown;
    return;
  }
  const std::uint8_t type = p.payload[0];
  if (locked_) return;
  if (type == 0) {  // stop: motors off (a fall, if airborne), not locked
    ++counters_.setpoints;
    crtp_priority_ = true;
    if (state_.flight_mode != idl::FlightMode::kLanded &&
        state_.flight_mode != idl::FlightMode::kCrashed &&
        state_.flight_mode != idl::FlightMode::kStopped) {
      // The model's only motors-off is the emergency stop, which latches: released again
      // once the drone is down (on_state), as the firmware's stop setpoint never locks.
      commands->push_back(command(idl::CommandMode::kEmergencyStop, now_ns));
      release_after_fall_ = true;
    }
    return;
  }
  const bool modern = config_.protocol_version >= 9;
  if ((type == 10 && modern) || type == 5) {
    if (p.size < 17) {
      ++counters_.unknown;
      return;
    }
    float v[4];
    std::memcpy(v, p.payload.data() + 1, sizeof v);
    idl::Command c = command(idl::CommandMode::kVelocity, now_ns);
    c.vx_mps = v[0];
    c.vy_mps = v[1];
    // The legacy type's yaw rate is negated by the firmware (crtp.md §4.2).
    c.yaw_rate_dps = type == 5 ? -v[2] : v[2];
    c.z_m = v[3];
    if (!std::isfinite(c.vx_mps) || !std::isfinite(c.vy_mps) || !std::isfinite(c.yaw_rate_dps) ||
        !std::isfinite(c.z_m)) {
      ++counters_.unknown;
      return;
    }
    ++counters_.setpoints;
    crtp_priority_ = true;
    commands->push_back(c);
    return;
  }
  ++counters_.unknown;  // a type this firmware does not decode (or type 10 on protocol <= 8)
}

void EmulatedCrazyflie::on_high_level(const CrtpPacket& p, std::uint64_t now_ns,
                                      std::vector<idl::Command>* commands) {
  if (p.channel != 0 || p.size < 1) {
    ++counters_.unknown;
    return;
  }
  const std::uint8_t cmd = p.payload[0];
  if (cmd != 7 && cmd != 8) {
    ++counters_.unknown;
    return;
  }
  constexpr std::uint8_t kEbusy = 16;
  if (p.size < 15) {
    ++counters_.unknown;
    return;
  }
  if (locked_ || crtp_priority_) {  // streamed setpoints not released with notify-stop
    ++counters_.hl_rejected;
    send(reply(CrtpPort::kHighLevel, 0, {cmd, 0, 0, kEbusy}));
    return;
  }
  float height = 0;
  std::memcpy(&height, p.payload.data() + 2, 4);
  idl::Command c = command(cmd == 7 ? idl::CommandMode::kTakeOff : idl::CommandMode::kLand, now_ns);
  c.z_m = std::isfinite(height) ? height : 0.0f;
  commands->push_back(c);
  send(reply(CrtpPort::kHighLevel, 0, {cmd, 0, 0, 0}));
}

void EmulatedCrazyflie::on_state(const idl::DroneState& state,
                                 std::vector<idl::Command>* commands) {
  state_ = state;
  if (release_after_fall_ && commands != nullptr && !locked_ &&
      state.flight_mode == idl::FlightMode::kStopped && state.position_m[2] < 0.02f &&
      std::abs(state.velocity_mps[2]) < 0.01f) {
    commands->push_back(command(idl::CommandMode::kResetEmergencyStop, state.stamp_ns));
    release_after_fall_ = false;
  }
}

void EmulatedCrazyflie::emergency_stop(std::uint64_t now_ns, std::vector<idl::Command>* commands) {
  release_after_fall_ = false;  // an emergency stop locks for good
  locked_ = true;               // latching: a reboot is needed
  commands->push_back(command(idl::CommandMode::kEmergencyStop, now_ns));
}

double EmulatedCrazyflie::log_value(std::uint16_t var_id) const noexcept {
  const idl::DroneState& s = state_;
  const bool flying = s.flight_mode == idl::FlightMode::kFlying ||
                      s.flight_mode == idl::FlightMode::kTakingOff ||
                      s.flight_mode == idl::FlightMode::kLanding;
  switch (var_id) {
    case kX: return static_cast<double>(s.position_m[0]);
    case kY: return static_cast<double>(s.position_m[1]);
    case kZ: return static_cast<double>(s.position_m[2]);
    case kVx: return static_cast<double>(s.velocity_mps[0]);
    case kVy: return static_cast<double>(s.velocity_mps[1]);
    case kVz: return static_cast<double>(s.velocity_mps[2]);
    case kRoll: return static_cast<double>(s.roll_deg);
    case kPitch:
      return -static_cast<double>(
          s.pitch_deg);  // stateEstimate.pitch keeps the legacy inverted sign
    case kYaw: return static_cast<double>(s.yaw_deg);
    case kVbat: return static_cast<double>(s.battery_v);
    case kVbatMv: return std::round(static_cast<double>(s.battery_v) * 1000.0);
    case kPmState: return static_cast<double>(s.battery_state);
    case kSupervisorInfo: {
      std::uint32_t bits = 0;
      if (!locked_ && s.flight_mode != idl::FlightMode::kCrashed)
        bits |= 1u << 0 | 1u << 1 | 1u << 3;
      if (flying) bits |= 1u << 4;
      if (locked_) bits |= 1u << 6;
      if (s.flight_mode == idl::FlightMode::kCrashed) bits |= 1u << 7;
      if (!crtp_priority_ && flying) bits |= 1u << 8;
      return bits;
    }
    case kRssi: return 40;
    case kFlightMode: return static_cast<double>(s.flight_mode);
    case kBodyVx: return static_cast<double>(s.body_velocity_mps[0]);
    case kBodyVy: return static_cast<double>(s.body_velocity_mps[1]);
    default: return 0.0;
  }
}

void EmulatedCrazyflie::tick(std::uint64_t now_ns) {
  if (config_.link_timeout_ns != 0 && last_heard_ns_ &&
      now_ns > *last_heard_ns_ + config_.link_timeout_ns && active_log_blocks() > 0) {
    for (Block& b : blocks_) b = Block{};  // radio.isConnected went false (crtp.md §7)
    ++counters_.link_timeouts;
  }
  const auto stamp = static_cast<std::uint32_t>((now_ns / 1'000'000u) & 0xFFFFFFu);
  for (std::size_t id = 0; id < blocks_.size(); ++id) {
    Block& b = blocks_[id];
    if (!b.running || now_ns < b.next_ns) continue;
    b.next_ns = (b.next_ns == 0 ? now_ns : b.next_ns) + b.period_ns;
    if (b.next_ns <= now_ns) b.next_ns = now_ns + b.period_ns;  // fell behind: no burst
    CrtpPacket p =
        reply(CrtpPort::kLog, 2,
              {static_cast<std::uint8_t>(id), static_cast<std::uint8_t>(stamp),
               static_cast<std::uint8_t>(stamp >> 8), static_cast<std::uint8_t>(stamp >> 16)});
    for (const protocol::LogOp& op : b.ops) {
      p.size = static_cast<std::uint8_t>(
          p.size + protocol::write_log_value(log_value(op.var_id), op.type,
                                             std::span<std::uint8_t>(p.payload).subspan(p.size)));
    }
    send(p);
  }
}

void EmulatedCrazyflie::on_depth(const idl::DepthFrame& frame) {
  if (params_[kStreamTof] == 0.0) return;
  protocol::TofFrameData d;
  d.resolution = frame.resolution;
  d.sensor = static_cast<std::uint8_t>(frame.sensor);
  d.drone_ms = static_cast<std::uint32_t>(frame.drone_stamp_ns / 1'000'000u);
  d.distance_mm = frame.distance_mm;
  d.status = frame.status;
  d.nb_target = frame.nb_target;
  std::array<CrtpPacket, protocol::kTofMaxChunks> chunks{};
  const std::size_t n = protocol::encode_tof_frame(d, tof_seq_++, chunks);
  for (std::size_t i = 0; i < n; ++i) send(chunks[i]);
  ++counters_.tof_frames;
}

}  // namespace tofpilot::emulator
