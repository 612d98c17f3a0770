// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/protocol/tof_framing.hpp"

#include <cstring>

namespace tofpilot::protocol {
namespace {

constexpr std::uint8_t kPlatformPort = static_cast<std::uint8_t>(CrtpPort::kPlatform);

std::size_t chunks_for(std::size_t body) noexcept {
  return (body + kTofChunkBytes - 1) / kTofChunkBytes;
}

}  // namespace

std::size_t encode_tof_frame(const TofFrameData& frame, std::uint8_t seq,
                             std::span<CrtpPacket, kTofMaxChunks> out) noexcept {
  if (frame.resolution != 4 && frame.resolution != 8) return 0;
  const std::size_t n = std::size_t{frame.resolution} * frame.resolution;
  std::array<std::uint8_t, kTofChunkBytes * kTofMaxChunks> body{};
  std::size_t at = 0;
  body[at++] = frame.resolution;
  body[at++] = frame.sensor;
  std::memcpy(body.data() + at, &frame.drone_ms, 4);
  at += 4;
  std::memcpy(body.data() + at, frame.distance_mm.data(), 2 * n);
  at += 2 * n;
  std::memcpy(body.data() + at, frame.status.data(), n);
  at += n;
  for (std::size_t z = 0; z < n; ++z) {
    if (frame.nb_target[z] != 0) body[at + z / 8] |= static_cast<std::uint8_t>(1u << (z % 8));
  }
  at += (n + 7) / 8;
  const std::size_t count = chunks_for(at);
  for (std::size_t i = 0; i < count; ++i) {
    CrtpPacket& p = out[i];
    p = CrtpPacket{};
    p.port = kPlatformPort;
    p.channel = kAppChannel;
    const std::size_t from = i * kTofChunkBytes;
    const std::size_t len = at - from < kTofChunkBytes ? at - from : kTofChunkBytes;
    p.payload[0] = seq;
    p.payload[1] = static_cast<std::uint8_t>((i << 4) | count);
    std::memcpy(p.payload.data() + 2, body.data() + from, len);
    p.size = static_cast<std::uint8_t>(2 + len);
  }
  return count;
}

void TofReassembler::abandon() noexcept {
  if (active_) ++counters_.frames_lost;
  active_ = false;
  received_ = 0;
}

std::optional<TofFrameData> TofReassembler::push(const CrtpPacket& p) noexcept {
  if (p.port != kPlatformPort || p.channel != kAppChannel) return std::nullopt;
  if (p.size < 3) {  // header + at least one byte
    ++counters_.chunks_bad;
    return std::nullopt;
  }
  const std::uint8_t seq = p.payload[0];
  const std::uint8_t index = static_cast<std::uint8_t>(p.payload[1] >> 4);
  const std::uint8_t count = static_cast<std::uint8_t>(p.payload[1] & 0x0F);
  const std::size_t len = p.size - 2u;
  if (count == 0 || index >= count || (index + 1 < count && len != kTofChunkBytes)) {
    ++counters_.chunks_bad;
    return std::nullopt;
  }
  if (!active_ || seq != seq_) {
    if (have_last_ && seq == last_seq_ && !(active_ && seq == seq_)) {
      ++counters_.chunks_stale;  // a late chunk of the frame just finished or given up
      return std::nullopt;
    }
    // A new frame: whatever was being collected is lost, and so is every skipped number.
    abandon();
    if (have_last_) {
      const std::uint8_t gap = static_cast<std::uint8_t>(seq - last_seq_ - 1);
      // A jump backwards (gap near 255) is a restarted sender, not 255 lost frames.
      if (gap < 128) counters_.frames_lost += gap;
    }
    active_ = true;
    have_last_ = true;
    seq_ = seq;
    last_seq_ = seq;
    count_ = count;
    received_ = 0;
  }
  if (count != count_) {
    ++counters_.chunks_bad;
    return std::nullopt;
  }
  const auto bit = static_cast<std::uint16_t>(1u << index);
  if ((received_ & bit) != 0) {
    ++counters_.chunks_duplicate;
    return std::nullopt;
  }
  received_ = static_cast<std::uint16_t>(received_ | bit);
  std::memcpy(body_.data() + std::size_t{index} * kTofChunkBytes, p.payload.data() + 2, len);
  chunk_size_[index] = static_cast<std::uint8_t>(len);
  if (received_ != (1u << count_) - 1u) return std::nullopt;
  return finish();
}

std::optional<TofFrameData> TofReassembler::finish() noexcept {
  active_ = false;
  const std::size_t total = std::size_t{count_ - 1u} * kTofChunkBytes + chunk_size_[count_ - 1u];
  TofFrameData f;
  f.resolution = body_[0];
  if ((f.resolution != 4 && f.resolution != 8) || total != tof_body_bytes(f.resolution) ||
      body_[1] > 1) {
    ++counters_.chunks_bad;  // every chunk arrived, but they do not make a frame
    ++counters_.frames_lost;
    return std::nullopt;
  }
  const std::size_t n = std::size_t{f.resolution} * f.resolution;
  std::size_t at = 1;
  f.sensor = body_[at++];
  std::memcpy(&f.drone_ms, body_.data() + at, 4);
  at += 4;
  std::memcpy(f.distance_mm.data(), body_.data() + at, 2 * n);
  at += 2 * n;
  std::memcpy(f.status.data(), body_.data() + at, n);
  at += n;
  for (std::size_t z = 0; z < n; ++z) {
    const unsigned bits = body_[at + z / 8];
    f.nb_target[z] = static_cast<std::uint8_t>((bits >> (z % 8)) & 1u);
  }
  ++counters_.frames;
  return f;
}

}  // namespace tofpilot::protocol
