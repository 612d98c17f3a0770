// SPDX-License-Identifier: Apache-2.0
// CRTP, the Crazyflie's packet protocol (../shared/docs/crtp.md §1-6): the packet codec and the
// commands the bridge sends. Written from the documented layouts. Decoding never reads past its
// input and reports problems as values; nothing here allocates or throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string_view>

namespace tofpilot::protocol {

inline constexpr std::size_t kCrtpMaxPayload = 30;  ///< CRTP_MAX_DATA_SIZE: never send more

/// Ports the bridge uses (crtp.md §2).
enum class CrtpPort : std::uint8_t {
  kConsole = 0,
  kParam = 2,
  kLog = 5,
  kLocalization = 6,
  kSetpoint = 7,
  kHighLevel = 8,
  kSupervisor = 9,
  kPlatform = 13,
  kLink = 15,
};

struct CrtpPacket {
  std::uint8_t port = 0;       ///< 0-15
  std::uint8_t channel = 0;    ///< 0-3
  std::uint8_t link_bits = 0;  ///< header bits 3..2 (safelink toggles); 0 when not used
  std::uint8_t size = 0;       ///< payload bytes used, 0-30
  std::array<std::uint8_t, kCrtpMaxPayload> payload{};

  [[nodiscard]] std::span<const std::uint8_t> data() const noexcept {
    return {payload.data(), size};
  }
  /// Port 15 channel 3: link-level filler, to be dropped above the transport.
  [[nodiscard]] bool is_null() const noexcept { return port == 15 && channel == 3; }
  friend bool operator==(const CrtpPacket&, const CrtpPacket&) = default;
};

enum class CrtpError : std::uint8_t {
  kEmpty,      ///< no header byte
  kOversized,  ///< more than 1 + 30 bytes
};
[[nodiscard]] std::string_view to_string(CrtpError e) noexcept;

/// A decoded packet or why there is none.
struct CrtpDecoded {
  std::optional<CrtpPacket> packet;
  CrtpError error = CrtpError::kEmpty;  ///< meaningful only without a packet
};

/// Parses one packet as it arrives (a UDP datagram, an ack payload): header, then 0-30 bytes.
[[nodiscard]] CrtpDecoded decode_crtp(std::span<const std::uint8_t> bytes) noexcept;

/// The wire bytes of `p` (1 + size); returns how many were written into `out`.
std::size_t encode_crtp(const CrtpPacket& p,
                        std::span<std::uint8_t, 1 + kCrtpMaxPayload> out) noexcept;

/// The header byte: port << 4 | link_bits << 2 | channel.
[[nodiscard]] constexpr std::uint8_t crtp_header(std::uint8_t port, std::uint8_t channel,
                                                 std::uint8_t link_bits = 0) noexcept {
  return static_cast<std::uint8_t>(((port & 0x0F) << 4) | ((link_bits & 0x03) << 2) |
                                   (channel & 0x03));
}

/// A packet with `bytes` as payload; std::nullopt if longer than 30 bytes.
[[nodiscard]] std::optional<CrtpPacket> make_packet(CrtpPort port, std::uint8_t channel,
                                                    std::span<const std::uint8_t> bytes) noexcept;

// ---- little-endian fields -------------------------------------------------------------------

/// Reads a little-endian value at `offset`; std::nullopt if it would run past the end.
template <typename T>
[[nodiscard]] std::optional<T> read_le(std::span<const std::uint8_t> bytes,
                                       std::size_t offset) noexcept;

/// Appends `v` (little-endian, as the host) to `p`'s payload; false, and nothing written, if it
/// would pass the 30-byte bound.
template <typename T>
bool append_le(CrtpPacket* p, T v) noexcept {
  if (p->size + sizeof(T) > kCrtpMaxPayload) return false;
  std::memcpy(p->payload.data() + p->size, &v, sizeof(T));
  p->size = static_cast<std::uint8_t>(p->size + sizeof(T));
  return true;
}

// ---- commands the bridge sends (crtp.md §3-6) ----------------------------------------------

/// The link's protocol version decides the hover type and where the emergency stop lives.
struct FirmwareProtocol {
  std::uint8_t version = 12;
  /// Hover type 10 (yaw rate as sent) from protocol 9; legacy type 5 (negated) before.
  [[nodiscard]] bool modern_hover() const noexcept { return version >= 9; }
  /// Emergency stop on the supervisor port from protocol 12; localization type 3 before.
  [[nodiscard]] bool supervisor_estop() const noexcept { return version >= 12; }
};

/// Platform port, channel 1, command 0: ask for the protocol version.
[[nodiscard]] CrtpPacket protocol_version_request() noexcept;
/// The version from the reply `[0, version]`; std::nullopt if `p` is not that reply.
[[nodiscard]] std::optional<std::uint8_t> parse_protocol_version(const CrtpPacket& p) noexcept;

/// Hover setpoint: body-frame vx, vy (m/s), yaw rate (deg/s, counter-clockwise positive), and
/// absolute height z (m). Type 10, or legacy type 5 with the yaw rate negated for protocol <= 8.
[[nodiscard]] CrtpPacket hover_setpoint(float vx_mps, float vy_mps, float yaw_rate_dps, float z_m,
                                        FirmwareProtocol protocol) noexcept;
/// Setpoint type 0: motors off, controllers disabled (what to stream on the ground).
[[nodiscard]] CrtpPacket stop_setpoint() noexcept;
/// Meta command 0: hand control back to the high-level commander (before take-off / land).
[[nodiscard]] CrtpPacket notify_setpoint_stop() noexcept;
/// High-level TAKEOFF_2 / LAND_2 to an absolute height over `duration_s`, keeping the yaw.
[[nodiscard]] CrtpPacket high_level_takeoff(float height_m, float duration_s) noexcept;
[[nodiscard]] CrtpPacket high_level_land(float height_m, float duration_s) noexcept;
/// Emergency stop: supervisor 0x03 (protocol >= 12) or localization type 3 (older).
[[nodiscard]] CrtpPacket emergency_stop(FirmwareProtocol protocol) noexcept;

}  // namespace tofpilot::protocol
