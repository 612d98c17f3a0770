// SPDX-License-Identifier: Apache-2.0
// ToF frames over the CRTP app channel (port 13, channel 2), in our own framing
// (docs/crtp-tof-framing.md): a frame is split into chunks of at most 28 bytes, each packet
// `[seq u8][index << 4 | count][chunk]`. The reassembler puts them back together in any order,
// drops what is malformed or incomplete, and counts every loss. No heap, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "tofpilot/protocol/crtp.hpp"

namespace tofpilot::protocol {

inline constexpr std::uint8_t kAppChannel = 2;     ///< platform port 13, channel 2
inline constexpr std::size_t kTofChunkBytes = 28;  ///< 30-byte payload minus the 2-byte header
inline constexpr std::size_t kTofMaxChunks = 15;   ///< the 4-bit count

/// What one frame carries (the DepthFrame's sensor data, on the drone's clock).
struct TofFrameData {
  std::uint8_t resolution = 8;  ///< zones per side: 4 or 8
  std::uint8_t sensor = 0;      ///< 0 front, 1 back
  std::uint32_t drone_ms = 0;   ///< drone clock when the frame was ranged (ms since boot)
  std::array<std::int16_t, 64> distance_mm{};
  std::array<std::uint8_t, 64> status{};
  std::array<std::uint8_t, 64> nb_target{};  ///< 0 or 1 (sent as a bit mask)
  friend bool operator==(const TofFrameData&, const TofFrameData&) = default;
};

/// Bytes of a frame's body: 6 + 3 n + ceil(n / 8) for n zones (8x8: 206 -> 8 chunks).
[[nodiscard]] constexpr std::size_t tof_body_bytes(std::uint8_t resolution) noexcept {
  const std::size_t n = std::size_t{resolution} * resolution;
  return 6 + 3 * n + (n + 7) / 8;
}

/// Splits `frame` (resolution 4 or 8) into app-channel packets; returns how many (0 for a bad
/// resolution).
std::size_t encode_tof_frame(const TofFrameData& frame, std::uint8_t seq,
                             std::span<CrtpPacket, kTofMaxChunks> out) noexcept;

/// Reassembles frames from app-channel packets of one drone.
class TofReassembler {
 public:
  struct Counters {
    std::uint64_t frames = 0;       ///< complete frames delivered
    std::uint64_t frames_lost = 0;  ///< started but incomplete, or skipped sequence numbers
    std::uint64_t chunks_bad = 0;   ///< malformed: short, bad index/count, wrong size, bad body
    std::uint64_t chunks_duplicate = 0;
    std::uint64_t chunks_stale = 0;  ///< for a frame already finished or given up
  };

  /// Takes one packet; returns the frame it completes, if any. Packets that are not on the app
  /// channel are ignored (not counted).
  std::optional<TofFrameData> push(const CrtpPacket& packet) noexcept;
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }

 private:
  void abandon() noexcept;
  std::optional<TofFrameData> finish() noexcept;

  bool active_ = false;     // a frame is being collected
  bool have_last_ = false;  // a frame was started before (for gaps and staleness)
  std::uint8_t seq_ = 0;
  std::uint8_t last_seq_ = 0;  // the last frame started (finished or abandoned)
  std::uint8_t count_ = 0;
  std::uint16_t received_ = 0;  // bit i: chunk i is here
  std::array<std::uint8_t, kTofChunkBytes * kTofMaxChunks> body_{};
  std::array<std::uint8_t, kTofMaxChunks> chunk_size_{};
  Counters counters_;
};

}  // namespace tofpilot::protocol
