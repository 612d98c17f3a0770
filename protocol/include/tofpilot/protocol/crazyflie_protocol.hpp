// SPDX-License-Identifier: Apache-2.0
// The Crazyflie's TOC, logging and parameter protocols (crtp.md §8-10), as pure functions over
// packets: requests the bridge sends, parsers for what the drone sends back (never reading past
// the packet, errors as values), the 24-bit log timestamp unwrap and a drone-to-host clock
// offset estimate. Shared by the bridge (client side) and the emulated Crazyflie (firmware
// side); fuzzed (bridge/fuzz).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tofpilot/protocol/crtp.hpp"

namespace tofpilot::protocol {

// ---- TOC (log port 5 and param port 2, channel 0; v2 commands) -------------------------------

inline constexpr std::uint8_t kTocGetItemV2 = 0x02;
inline constexpr std::uint8_t kTocGetInfoV2 = 0x03;

struct TocInfo {
  std::uint16_t count = 0;
  std::uint32_t crc = 0;
  std::uint8_t max_blocks = 0;  ///< log TOC only
  std::uint8_t max_ops = 0;     ///< log TOC only
};

struct TocItem {
  std::uint16_t id = 0;
  std::uint8_t type = 0;  ///< log: type code (low nibble); param: type + flags (0x40 read-only)
  std::string group;
  std::string name;
  [[nodiscard]] std::string full_name() const { return group + "." + name; }
  friend bool operator==(const TocItem&, const TocItem&) = default;
};

struct Toc {
  std::uint8_t port = 0;
  std::uint32_t crc = 0;
  std::vector<TocItem> items;  ///< by id (items[i].id == i)
  [[nodiscard]] const TocItem* find(std::string_view full_name) const;
};

[[nodiscard]] CrtpPacket toc_info_request(CrtpPort port) noexcept;
[[nodiscard]] CrtpPacket toc_item_request(CrtpPort port, std::uint16_t id) noexcept;
/// `[3][count u16][crc u32]([max blocks][max ops])`; nullopt if `p` is not that reply.
[[nodiscard]] std::optional<TocInfo> parse_toc_info(const CrtpPacket& p, CrtpPort port) noexcept;
/// `[2][id u16][type][group\0][name\0]`; nullopt if not that reply or the names are not
/// terminated inside the packet.
[[nodiscard]] std::optional<TocItem> parse_toc_item(const CrtpPacket& p, CrtpPort port);
/// The id a GET_ITEM_V2 reply is for (also the 1-byte "out of range" reply has none: nullopt).
[[nodiscard]] std::optional<std::uint16_t> toc_item_reply_id(const CrtpPacket& p,
                                                             CrtpPort port) noexcept;

// ---- log values ------------------------------------------------------------------------------

/// Log type codes (crtp.md §8.4).
enum class LogType : std::uint8_t {
  kUint8 = 1,
  kUint16 = 2,
  kUint32 = 3,
  kInt8 = 4,
  kInt16 = 5,
  kInt32 = 6,
  kFloat = 7,
  kFp16 = 8,
};
/// Bytes a value of type `t` takes in a data packet; 0 for an unknown code.
[[nodiscard]] std::size_t log_type_size(std::uint8_t t) noexcept;
/// IEEE 754 half precision to float (sub-normals, infinities and NaN included).
[[nodiscard]] float fp16_to_float(std::uint16_t h) noexcept;
[[nodiscard]] std::uint16_t float_to_fp16(float f) noexcept;
/// Reads one value of type `t` at `offset`; nullopt if it runs past the end or `t` is unknown.
[[nodiscard]] std::optional<double> read_log_value(std::span<const std::uint8_t> bytes,
                                                   std::size_t offset, std::uint8_t t) noexcept;
/// Writes `v` as type `t` (what the emulated firmware sends); returns bytes written, 0 if no room.
std::size_t write_log_value(double v, std::uint8_t t, std::span<std::uint8_t> out) noexcept;

// ---- log blocks (port 5, channel 1 control, channel 2 data) ----------------------------------

inline constexpr std::size_t kLogMaxValueBytes = 26;  ///< LOG_MAX_LEN
inline constexpr std::uint8_t kLogCreateBlockV2 = 0x06;
inline constexpr std::uint8_t kLogAppendBlockV2 = 0x07;
inline constexpr std::uint8_t kLogDeleteBlock = 0x02;
inline constexpr std::uint8_t kLogStartBlock = 0x03;
inline constexpr std::uint8_t kLogStopBlock = 0x04;
inline constexpr std::uint8_t kLogReset = 0x05;
inline constexpr std::uint8_t kLogStartBlockV2 = 0x08;
inline constexpr std::uint8_t kErrNoEnt = 2;
inline constexpr std::uint8_t kErrExist = 17;
inline constexpr std::uint8_t kErrNoMem = 12;
inline constexpr std::uint8_t kErr2Big = 7;

struct LogOp {
  std::uint16_t var_id = 0;
  std::uint8_t type = 0;  ///< the type to send (low nibble)
};

/// CREATE_BLOCK_V2 for up to 9 ops; nullopt if they would not fit one packet or exceed 26 value
/// bytes (what the firmware would refuse with E2BIG).
[[nodiscard]] std::optional<CrtpPacket> log_create_block(std::uint8_t block_id,
                                                         std::span<const LogOp> ops) noexcept;
[[nodiscard]] CrtpPacket log_start_block(std::uint8_t block_id, std::uint16_t period_ms) noexcept;
[[nodiscard]] CrtpPacket log_stop_block(std::uint8_t block_id) noexcept;
[[nodiscard]] CrtpPacket log_delete_block(std::uint8_t block_id) noexcept;
[[nodiscard]] CrtpPacket log_reset() noexcept;

/// Every control reply is `[cmd][block id][errno]` (RESET: block id 0).
struct LogControlReply {
  std::uint8_t command = 0;
  std::uint8_t block_id = 0;
  std::uint8_t error = 0;  ///< 0 = OK
};
[[nodiscard]] std::optional<LogControlReply> parse_log_control_reply(const CrtpPacket& p) noexcept;

/// A data packet: `[block id][ms since boot, u24][values...]`.
struct LogData {
  std::uint8_t block_id = 0;
  std::uint32_t stamp24_ms = 0;
  std::span<const std::uint8_t> values;  ///< into the packet
};
[[nodiscard]] std::optional<LogData> parse_log_data(const CrtpPacket& p) noexcept;

/// Unwraps the 24-bit millisecond stamp (wraps every 4.66 h) into ms since boot. A large step
/// back that is not a wrap is a reboot: the count starts again (`reboots()`).
class Stamp24Unwrapper {
 public:
  std::uint64_t unwrap(std::uint32_t stamp24_ms) noexcept;
  void reset() noexcept { have_ = false; }
  [[nodiscard]] std::uint32_t reboots() const noexcept { return reboots_; }

 private:
  bool have_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t epoch_ms_ = 0;
  std::uint32_t reboots_ = 0;
};

/// Host-minus-drone clock offset: the minimum of (host receive time - drone stamp) over a sliding
/// window, i.e. the least-delayed packet (crtp.md §8.3). Window in host time.
class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(std::int64_t window_ns = 10'000'000'000) : window_ns_(window_ns) {}
  void add(std::int64_t host_ns, std::int64_t drone_ns);
  [[nodiscard]] std::optional<std::int64_t> offset_ns() const noexcept;
  void reset() noexcept { samples_.clear(); }

 private:
  std::int64_t window_ns_;
  std::deque<std::pair<std::int64_t, std::int64_t>> samples_;  // (host time, offset), min-queue
};

// ---- parameters (port 2: channel 1 read, channel 2 write) -----------------------------------

inline constexpr std::uint8_t kParamReadOnly = 0x40;
/// Bytes of a parameter of TOC type `t` (low nibble: size bits 1..0); 0 if unknown.
[[nodiscard]] std::size_t param_type_size(std::uint8_t t) noexcept;
[[nodiscard]] CrtpPacket param_read_request(std::uint16_t id) noexcept;
/// Write `value` as TOC type `t`; nullopt for a type we cannot encode.
[[nodiscard]] std::optional<CrtpPacket> param_write_request(std::uint16_t id, std::uint8_t t,
                                                            double value) noexcept;
struct ParamReply {
  std::uint16_t id = 0;
  std::uint8_t error = 0;             ///< read: status byte (0 OK); write: 0 for an echo
  std::optional<double> value;        ///< decoded with the TOC type, when given one
  std::span<const std::uint8_t> raw;  ///< the value bytes, into the packet
};
/// A read reply `[id u16][status][value]`.
[[nodiscard]] std::optional<ParamReply> parse_param_read_reply(
    const CrtpPacket& p, std::optional<std::uint8_t> type) noexcept;
/// A write reply: the echo `[id u16][value]`, or `[id u16][error]` when shorter than the value.
[[nodiscard]] std::optional<ParamReply> parse_param_write_reply(const CrtpPacket& p,
                                                                std::uint8_t type) noexcept;
/// Reads a parameter value of TOC type `t` from `bytes` at `offset`.
[[nodiscard]] std::optional<double> read_param_value(std::span<const std::uint8_t> bytes,
                                                     std::size_t offset, std::uint8_t t) noexcept;
std::size_t write_param_value(double v, std::uint8_t t, std::span<std::uint8_t> out) noexcept;

}  // namespace tofpilot::protocol
