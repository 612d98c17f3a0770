// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/protocol/crtp.hpp"

#include <cstring>

namespace tofpilot::protocol {

std::string_view to_string(CrtpError e) noexcept {
  switch (e) {
    case CrtpError::kEmpty: return "empty packet";
    case CrtpError::kOversized: return "longer than 31 bytes";
  }
  return "?";
}

CrtpDecoded decode_crtp(std::span<const std::uint8_t> bytes) noexcept {
  CrtpDecoded out;
  if (bytes.empty()) {
    out.error = CrtpError::kEmpty;
    return out;
  }
  if (bytes.size() > 1 + kCrtpMaxPayload) {
    out.error = CrtpError::kOversized;
    return out;
  }
  CrtpPacket p;
  const std::uint8_t h = bytes[0];
  p.port = static_cast<std::uint8_t>(h >> 4);
  p.link_bits = static_cast<std::uint8_t>((h >> 2) & 0x03);
  p.channel = static_cast<std::uint8_t>(h & 0x03);
  p.size = static_cast<std::uint8_t>(bytes.size() - 1);
  if (p.size > 0) std::memcpy(p.payload.data(), bytes.data() + 1, p.size);
  out.packet = p;
  return out;
}

std::size_t encode_crtp(const CrtpPacket& p,
                        std::span<std::uint8_t, 1 + kCrtpMaxPayload> out) noexcept {
  const std::size_t n = p.size < kCrtpMaxPayload ? p.size : kCrtpMaxPayload;
  out[0] = crtp_header(p.port, p.channel, p.link_bits);
  std::memcpy(out.data() + 1, p.payload.data(), n);
  return 1 + n;
}

std::optional<CrtpPacket> make_packet(CrtpPort port, std::uint8_t channel,
                                      std::span<const std::uint8_t> bytes) noexcept {
  if (bytes.size() > kCrtpMaxPayload) return std::nullopt;
  CrtpPacket p;
  p.port = static_cast<std::uint8_t>(port);
  p.channel = static_cast<std::uint8_t>(channel & 0x03);
  p.size = static_cast<std::uint8_t>(bytes.size());
  if (!bytes.empty()) std::memcpy(p.payload.data(), bytes.data(), bytes.size());
  return p;
}

template <typename T>
std::optional<T> read_le(std::span<const std::uint8_t> bytes, std::size_t offset) noexcept {
  if (offset > bytes.size() || bytes.size() - offset < sizeof(T)) return std::nullopt;
  // The host is little-endian (x86-64, AArch64); so is CRTP.
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof(T));
  return v;
}
template std::optional<std::uint8_t> read_le(std::span<const std::uint8_t>, std::size_t) noexcept;
template std::optional<std::uint16_t> read_le(std::span<const std::uint8_t>, std::size_t) noexcept;
template std::optional<std::uint32_t> read_le(std::span<const std::uint8_t>, std::size_t) noexcept;
template std::optional<std::int16_t> read_le(std::span<const std::uint8_t>, std::size_t) noexcept;
template std::optional<std::int32_t> read_le(std::span<const std::uint8_t>, std::size_t) noexcept;
template std::optional<float> read_le(std::span<const std::uint8_t>, std::size_t) noexcept;

namespace {

/// Builds a payload field by field (little-endian), never past 30 bytes.
class PayloadWriter {
 public:
  PayloadWriter(CrtpPort port, std::uint8_t channel) {
    p_.port = static_cast<std::uint8_t>(port);
    p_.channel = channel;
  }
  template <typename T>
  PayloadWriter& put(T v) noexcept {
    append_le(&p_, v);
    return *this;
  }
  [[nodiscard]] CrtpPacket packet() const noexcept { return p_; }

 private:
  CrtpPacket p_;
};

constexpr std::uint8_t kAllGroups = 0;  // group mask 0: every Crazyflie

}  // namespace

CrtpPacket protocol_version_request() noexcept {
  return PayloadWriter(CrtpPort::kPlatform, 1).put<std::uint8_t>(0).packet();
}

std::optional<std::uint8_t> parse_protocol_version(const CrtpPacket& p) noexcept {
  if (p.port != static_cast<std::uint8_t>(CrtpPort::kPlatform) || p.channel != 1 || p.size < 2 ||
      p.payload[0] != 0) {
    return std::nullopt;
  }
  return p.payload[1];
}

CrtpPacket hover_setpoint(float vx_mps, float vy_mps, float yaw_rate_dps, float z_m,
                          FirmwareProtocol protocol) noexcept {
  const bool modern = protocol.modern_hover();
  return PayloadWriter(CrtpPort::kSetpoint, 0)
      .put<std::uint8_t>(modern ? 10 : 5)
      .put(vx_mps)
      .put(vy_mps)
      .put(modern ? yaw_rate_dps : -yaw_rate_dps)  // legacy type 5: the firmware negates
      .put(z_m)
      .packet();
}

CrtpPacket stop_setpoint() noexcept {
  return PayloadWriter(CrtpPort::kSetpoint, 0).put<std::uint8_t>(0).packet();
}

CrtpPacket notify_setpoint_stop() noexcept {
  return PayloadWriter(CrtpPort::kSetpoint, 1).put<std::uint8_t>(0).put<std::uint32_t>(0).packet();
}

namespace {

CrtpPacket high_level(std::uint8_t command, float height_m, float duration_s) noexcept {
  return PayloadWriter(CrtpPort::kHighLevel, 0)
      .put(command)
      .put(kAllGroups)
      .put(height_m)
      .put(0.0f)             // yaw (rad), unused with useCurrentYaw
      .put<std::uint8_t>(1)  // useCurrentYaw
      .put(duration_s)
      .packet();
}

}  // namespace

CrtpPacket high_level_takeoff(float height_m, float duration_s) noexcept {
  return high_level(7, height_m, duration_s);  // TAKEOFF_2
}

CrtpPacket high_level_land(float height_m, float duration_s) noexcept {
  return high_level(8, height_m, duration_s);  // LAND_2
}

CrtpPacket emergency_stop(FirmwareProtocol protocol) noexcept {
  if (protocol.supervisor_estop()) {
    return PayloadWriter(CrtpPort::kSupervisor, 1).put<std::uint8_t>(0x03).packet();
  }
  return PayloadWriter(CrtpPort::kLocalization, 1).put<std::uint8_t>(3).packet();
}

}  // namespace tofpilot::protocol
