// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/protocol/crazyflie_protocol.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace tofpilot::protocol {

namespace {

constexpr std::uint8_t port_of(CrtpPort p) noexcept { return static_cast<std::uint8_t>(p); }

bool is(const CrtpPacket& p, CrtpPort port, std::uint8_t channel) noexcept {
  return p.port == port_of(port) && p.channel == channel;
}

CrtpPacket packet(CrtpPort port, std::uint8_t channel) noexcept {
  CrtpPacket p;
  p.port = port_of(port);
  p.channel = channel;
  return p;
}

template <typename T>
std::optional<double> read_as(std::span<const std::uint8_t> b, std::size_t offset) noexcept {
  const auto v = read_le<T>(b, offset);
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

template <typename T>
std::size_t write_as(double v, std::span<std::uint8_t> out) noexcept {
  if (out.size() < sizeof(T)) return 0;
  T t{};
  if constexpr (std::is_floating_point_v<T>) {
    t = static_cast<T>(v);
  } else {
    // Saturate: a value out of range (or NaN) must not be undefined behaviour.
    const double lo = static_cast<double>(std::numeric_limits<T>::min());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    if (std::isnan(v)) {
      t = T{0};
    } else if (v <= lo) {
      t = std::numeric_limits<T>::min();
    } else if (v >= hi) {  // (hi rounds up for 64-bit types: compare before converting)
      t = std::numeric_limits<T>::max();
    } else {
      t = static_cast<T>(std::nearbyint(v));
    }
  }
  std::memcpy(out.data(), &t, sizeof(T));
  return sizeof(T);
}

}  // namespace

// ---- TOC ------------------------------------------------------------------------------------

const TocItem* Toc::find(std::string_view full_name) const {
  for (const TocItem& i : items) {
    if (i.group.size() + 1 + i.name.size() == full_name.size() &&
        full_name.substr(0, i.group.size()) == i.group && full_name[i.group.size()] == '.' &&
        full_name.substr(i.group.size() + 1) == i.name) {
      return &i;
    }
  }
  return nullptr;
}

CrtpPacket toc_info_request(CrtpPort port) noexcept {
  CrtpPacket p = packet(port, 0);
  append_le<std::uint8_t>(&p, kTocGetInfoV2);
  return p;
}

CrtpPacket toc_item_request(CrtpPort port, std::uint16_t id) noexcept {
  CrtpPacket p = packet(port, 0);
  append_le<std::uint8_t>(&p, kTocGetItemV2);
  append_le<std::uint16_t>(&p, id);
  return p;
}

std::optional<TocInfo> parse_toc_info(const CrtpPacket& p, CrtpPort port) noexcept {
  if (!is(p, port, 0) || p.size < 7 || p.payload[0] != kTocGetInfoV2) return std::nullopt;
  TocInfo info;
  info.count = *read_le<std::uint16_t>(p.data(), 1);
  info.crc = *read_le<std::uint32_t>(p.data(), 3);
  if (p.size >= 9) {
    info.max_blocks = p.payload[7];
    info.max_ops = p.payload[8];
  }
  return info;
}

std::optional<std::uint16_t> toc_item_reply_id(const CrtpPacket& p, CrtpPort port) noexcept {
  if (!is(p, port, 0) || p.size < 3 || p.payload[0] != kTocGetItemV2) return std::nullopt;
  return read_le<std::uint16_t>(p.data(), 1);
}

std::optional<TocItem> parse_toc_item(const CrtpPacket& p, CrtpPort port) {
  const auto id = toc_item_reply_id(p, port);
  if (!id || p.size < 4) return std::nullopt;
  const std::span<const std::uint8_t> d = p.data();
  // Two NUL-terminated strings after [2][id][type], both inside the packet.
  const auto end1 = std::find(d.begin() + 4, d.end(), std::uint8_t{0});
  if (end1 == d.end()) return std::nullopt;
  const auto end2 = std::find(end1 + 1, d.end(), std::uint8_t{0});
  if (end2 == d.end()) return std::nullopt;
  TocItem item;
  item.id = *id;
  item.type = d[3];
  item.group.assign(d.begin() + 4, end1);
  item.name.assign(end1 + 1, end2);
  if (item.group.empty() || item.name.empty()) return std::nullopt;
  return item;
}

// ---- log values -----------------------------------------------------------------------------

std::size_t log_type_size(std::uint8_t t) noexcept {
  switch (static_cast<LogType>(t & 0x0F)) {
    case LogType::kUint8:
    case LogType::kInt8: return 1;
    case LogType::kUint16:
    case LogType::kInt16:
    case LogType::kFp16: return 2;
    case LogType::kUint32:
    case LogType::kInt32:
    case LogType::kFloat: return 4;
  }
  return 0;
}

float fp16_to_float(std::uint16_t h) noexcept {
  const std::uint32_t sign = (h >> 15) & 0x1;
  const std::uint32_t exp = (h >> 10) & 0x1F;
  const std::uint32_t mant = h & 0x3FF;
  float v = 0.0f;
  if (exp == 0) {
    v = std::ldexp(static_cast<float>(mant), -24);  // sub-normal (or zero)
  } else if (exp == 31) {
    v = mant == 0 ? std::numeric_limits<float>::infinity()
                  : std::numeric_limits<float>::quiet_NaN();
  } else {
    v = std::ldexp(static_cast<float>(mant | 0x400), static_cast<int>(exp) - 25);
  }
  return sign ? -v : v;
}

std::uint16_t float_to_fp16(float f) noexcept {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000);
  if (std::isnan(f)) return static_cast<std::uint16_t>(sign | 0x7E00);
  const float a = std::fabs(f);
  if (a >= 65520.0f) return static_cast<std::uint16_t>(sign | 0x7C00);  // rounds to infinity
  if (a < std::ldexp(1.0f, -24) / 2) return sign;
  int e = 0;
  const float m = std::frexp(a, &e);  // a = m * 2^e, m in [0.5, 1)
  if (e < -13) {                      // sub-normal: mantissa in units of 2^-24
    return static_cast<std::uint16_t>(
        sign | static_cast<std::uint16_t>(std::nearbyint(std::ldexp(a, 24))));
  }
  auto mant = static_cast<std::uint32_t>(std::nearbyint(std::ldexp(m, 11)));  // 1024..2048
  int exp = e + 14;
  if (mant == 2048) {
    mant = 1024;
    ++exp;
  }
  if (exp >= 31) return static_cast<std::uint16_t>(sign | 0x7C00);
  return static_cast<std::uint16_t>(sign | (static_cast<std::uint32_t>(exp) << 10) |
                                    (mant & 0x3FF));
}

std::optional<double> read_log_value(std::span<const std::uint8_t> b, std::size_t offset,
                                     std::uint8_t t) noexcept {
  switch (static_cast<LogType>(t & 0x0F)) {
    case LogType::kUint8: return read_as<std::uint8_t>(b, offset);
    case LogType::kUint16: return read_as<std::uint16_t>(b, offset);
    case LogType::kUint32: return read_as<std::uint32_t>(b, offset);
    case LogType::kInt8: {
      const auto v = read_le<std::uint8_t>(b, offset);
      if (!v) return std::nullopt;
      return static_cast<double>(static_cast<std::int8_t>(*v));
    }
    case LogType::kInt16: return read_as<std::int16_t>(b, offset);
    case LogType::kInt32: return read_as<std::int32_t>(b, offset);
    case LogType::kFloat: return read_as<float>(b, offset);
    case LogType::kFp16: {
      const auto h = read_le<std::uint16_t>(b, offset);
      if (!h) return std::nullopt;
      return static_cast<double>(fp16_to_float(*h));
    }
  }
  return std::nullopt;
}

std::size_t write_log_value(double v, std::uint8_t t, std::span<std::uint8_t> out) noexcept {
  switch (static_cast<LogType>(t & 0x0F)) {
    case LogType::kUint8: return write_as<std::uint8_t>(v, out);
    case LogType::kUint16: return write_as<std::uint16_t>(v, out);
    case LogType::kUint32: return write_as<std::uint32_t>(v, out);
    case LogType::kInt8: return write_as<std::int8_t>(v, out);
    case LogType::kInt16: return write_as<std::int16_t>(v, out);
    case LogType::kInt32: return write_as<std::int32_t>(v, out);
    case LogType::kFloat: return write_as<float>(v, out);
    case LogType::kFp16: {
      if (out.size() < 2) return 0;
      const std::uint16_t h = float_to_fp16(static_cast<float>(v));
      std::memcpy(out.data(), &h, 2);
      return 2;
    }
  }
  return 0;
}

// ---- log blocks -----------------------------------------------------------------------------

std::optional<CrtpPacket> log_create_block(std::uint8_t block_id,
                                           std::span<const LogOp> ops) noexcept {
  if (ops.empty() || 2 + 3 * ops.size() > kCrtpMaxPayload) return std::nullopt;
  std::size_t bytes = 0;
  for (const LogOp& op : ops) {
    const std::size_t n = log_type_size(op.type);
    if (n == 0) return std::nullopt;
    bytes += n;
  }
  if (bytes > kLogMaxValueBytes) return std::nullopt;
  CrtpPacket p = packet(CrtpPort::kLog, 1);
  append_le<std::uint8_t>(&p, kLogCreateBlockV2);
  append_le<std::uint8_t>(&p, block_id);
  for (const LogOp& op : ops) {
    append_le<std::uint8_t>(&p, static_cast<std::uint8_t>(op.type & 0x0F));
    append_le<std::uint16_t>(&p, op.var_id);
  }
  return p;
}

CrtpPacket log_start_block(std::uint8_t block_id, std::uint16_t period_ms) noexcept {
  CrtpPacket p = packet(CrtpPort::kLog, 1);
  append_le<std::uint8_t>(&p, kLogStartBlockV2);
  append_le<std::uint8_t>(&p, block_id);
  append_le<std::uint16_t>(&p, period_ms);
  return p;
}

CrtpPacket log_stop_block(std::uint8_t block_id) noexcept {
  CrtpPacket p = packet(CrtpPort::kLog, 1);
  append_le<std::uint8_t>(&p, kLogStopBlock);
  append_le<std::uint8_t>(&p, block_id);
  return p;
}

CrtpPacket log_delete_block(std::uint8_t block_id) noexcept {
  CrtpPacket p = packet(CrtpPort::kLog, 1);
  append_le<std::uint8_t>(&p, kLogDeleteBlock);
  append_le<std::uint8_t>(&p, block_id);
  return p;
}

CrtpPacket log_reset() noexcept {
  CrtpPacket p = packet(CrtpPort::kLog, 1);
  append_le<std::uint8_t>(&p, kLogReset);
  return p;
}

std::optional<LogControlReply> parse_log_control_reply(const CrtpPacket& p) noexcept {
  if (!is(p, CrtpPort::kLog, 1) || p.size < 3) return std::nullopt;
  return LogControlReply{p.payload[0], p.payload[1], p.payload[2]};
}

std::optional<LogData> parse_log_data(const CrtpPacket& p) noexcept {
  if (!is(p, CrtpPort::kLog, 2) || p.size < 4) return std::nullopt;
  LogData d;
  d.block_id = p.payload[0];
  d.stamp24_ms = static_cast<std::uint32_t>(p.payload[1]) |
                 (static_cast<std::uint32_t>(p.payload[2]) << 8) |
                 (static_cast<std::uint32_t>(p.payload[3]) << 16);
  d.values = p.data().subspan(4);
  return d;
}

std::uint64_t Stamp24Unwrapper::unwrap(std::uint32_t stamp) noexcept {
  constexpr std::uint32_t kWrap = 1u << 24;
  constexpr std::uint32_t kNearEdgeMs = 60'000;  // a wrap goes from the last minute to the first
  stamp &= kWrap - 1;
  if (have_ && stamp < last_) {
    if (last_ > kWrap - kNearEdgeMs && stamp < kNearEdgeMs) {
      epoch_ms_ += kWrap;
    } else if (last_ - stamp > 2'000) {  // far back, not a wrap and not reordering: a reboot
      epoch_ms_ = 0;
      ++reboots_;
    }
  }
  have_ = true;
  // Small reordering keeps the later `last_`, so a late packet does not look like a reboot.
  if (!(stamp < last_ && last_ - stamp <= 2'000)) last_ = stamp;
  return epoch_ms_ + stamp;
}

void ClockOffsetEstimator::add(std::int64_t host_ns, std::int64_t drone_ns) {
  const std::int64_t offset = host_ns - drone_ns;
  // A monotonic queue: the front is the window's minimum.
  while (!samples_.empty() && samples_.back().second >= offset) samples_.pop_back();
  samples_.emplace_back(host_ns, offset);
  while (samples_.front().first < host_ns - window_ns_) samples_.pop_front();
}

std::optional<std::int64_t> ClockOffsetEstimator::offset_ns() const noexcept {
  if (samples_.empty()) return std::nullopt;
  return samples_.front().second;
}

// ---- parameters -----------------------------------------------------------------------------

std::size_t param_type_size(std::uint8_t t) noexcept { return std::size_t{1} << (t & 0x03); }

std::optional<double> read_param_value(std::span<const std::uint8_t> b, std::size_t offset,
                                       std::uint8_t t) noexcept {
  const bool is_float = (t & 0x04) != 0;
  const bool is_unsigned = (t & 0x08) != 0;
  switch (t & 0x03) {
    case 0:
      if (is_float) return std::nullopt;
      if (is_unsigned) return read_as<std::uint8_t>(b, offset);
      {
        const auto v = read_le<std::uint8_t>(b, offset);
        if (!v) return std::nullopt;
        return static_cast<double>(static_cast<std::int8_t>(*v));
      }
    case 1:
      if (is_float) {
        const auto h = read_le<std::uint16_t>(b, offset);
        if (!h) return std::nullopt;
        return static_cast<double>(fp16_to_float(*h));
      }
      return is_unsigned ? read_as<std::uint16_t>(b, offset) : read_as<std::int16_t>(b, offset);
    case 2:
      if (is_float) return read_as<float>(b, offset);
      return is_unsigned ? read_as<std::uint32_t>(b, offset) : read_as<std::int32_t>(b, offset);
    default: {
      if (offset > b.size() || b.size() - offset < 8) return std::nullopt;
      if (is_float) {
        double d = 0;
        std::memcpy(&d, b.data() + offset, 8);
        return d;
      }
      std::uint64_t u = 0;
      std::memcpy(&u, b.data() + offset, 8);
      return is_unsigned ? static_cast<double>(u)
                         : static_cast<double>(static_cast<std::int64_t>(u));
    }
  }
}

std::size_t write_param_value(double v, std::uint8_t t, std::span<std::uint8_t> out) noexcept {
  const bool is_float = (t & 0x04) != 0;
  const bool is_unsigned = (t & 0x08) != 0;
  switch (t & 0x03) {
    case 0:
      if (is_float) return 0;
      return is_unsigned ? write_as<std::uint8_t>(v, out) : write_as<std::int8_t>(v, out);
    case 1:
      if (is_float) {
        if (out.size() < 2) return 0;
        const std::uint16_t h = float_to_fp16(static_cast<float>(v));
        std::memcpy(out.data(), &h, 2);
        return 2;
      }
      return is_unsigned ? write_as<std::uint16_t>(v, out) : write_as<std::int16_t>(v, out);
    case 2:
      if (is_float) return write_as<float>(v, out);
      return is_unsigned ? write_as<std::uint32_t>(v, out) : write_as<std::int32_t>(v, out);
    default:
      if (is_float) return write_as<double>(v, out);
      return is_unsigned ? write_as<std::uint64_t>(v, out) : write_as<std::int64_t>(v, out);
  }
}

CrtpPacket param_read_request(std::uint16_t id) noexcept {
  CrtpPacket p = packet(CrtpPort::kParam, 1);
  append_le<std::uint16_t>(&p, id);
  return p;
}

std::optional<CrtpPacket> param_write_request(std::uint16_t id, std::uint8_t t,
                                              double value) noexcept {
  CrtpPacket p = packet(CrtpPort::kParam, 2);
  append_le<std::uint16_t>(&p, id);
  const std::size_t n =
      write_param_value(value, t, std::span<std::uint8_t>(p.payload).subspan(p.size));
  if (n == 0) return std::nullopt;
  p.size = static_cast<std::uint8_t>(p.size + n);
  return p;
}

std::optional<ParamReply> parse_param_read_reply(const CrtpPacket& p,
                                                 std::optional<std::uint8_t> type) noexcept {
  if (!is(p, CrtpPort::kParam, 1) || p.size < 3) return std::nullopt;
  ParamReply r;
  r.id = *read_le<std::uint16_t>(p.data(), 0);
  r.error = p.payload[2];
  r.raw = p.data().subspan(3);
  if (r.error == 0 && type) r.value = read_param_value(p.data(), 3, *type);
  return r;
}

std::optional<ParamReply> parse_param_write_reply(const CrtpPacket& p, std::uint8_t type) noexcept {
  if (!is(p, CrtpPort::kParam, 2) || p.size < 3) return std::nullopt;
  ParamReply r;
  r.id = *read_le<std::uint16_t>(p.data(), 0);
  r.raw = p.data().subspan(2);
  if (r.raw.size() >= param_type_size(type)) {
    r.value = read_param_value(p.data(), 2, type);
  } else {
    r.error = p.payload[2];
  }
  return r;
}

}  // namespace tofpilot::protocol
