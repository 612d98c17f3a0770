// SPDX-License-Identifier: Apache-2.0
// File formats of the Cortex-M4 bench (tools/m4-bench), shared by the host converter
// (host/m4_bench_host.cpp) and the bare-metal harness (bench_main.cpp). Header only: no heap,
// no exceptions, no library calls; every multi-byte value is little-endian and written byte
// by byte, so the files do not depend on struct layout or padding.
//
// frames.bin (host -> guest)
//   file header   4 x u32: kFramesMagic, kFormatVersion, record count, total frame count
//   per record    3 x u32: frame count, grid width (4 or 8), policy (kPolicyPaper or
//                 kPolicyTofpilot)
//                 then per frame kFrameBytes bytes:
//                   64 x i16 distance_mm, 64 x u8 nb_target, 64 x u8 status (zone order;
//                   a 4x4 record uses the first 16 entries of each array, the rest is 0),
//                   5 x f32 the state estimate before the frame (MotionEstimate: vx, vy,
//                   yaw rate, height, pitch; the paper policy ignores it)
//
// decisions (expected.bin from the host core, m4_out.bin from the guest; identical layout)
//   file header   4 x u32: kDecisionsMagic, kFormatVersion, kDecisionWords, record count
//   per record    1 x u32: frame count
//                 then per frame kDecisionWords x u32, see kDecisionWordNames
//                 (floats as their IEEE-754 bit patterns, integers zero/sign-extended)
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/tofpilot_policy.hpp"

namespace tofpilot::onboard::m4bench {

inline constexpr std::uint32_t kFramesMagic = 0x52465054u;     // "TPFR"
inline constexpr std::uint32_t kDecisionsMagic = 0x43445054u;  // "TPDC"
inline constexpr std::uint32_t kFormatVersion = 2;
inline constexpr std::uint32_t kPolicyPaper = 0;
inline constexpr std::uint32_t kPolicyTofpilot = 1;

inline constexpr std::size_t kFileHeaderBytes = 16;
inline constexpr std::size_t kFrameRecordHeaderBytes = 12;
inline constexpr std::size_t kDecisionRecordHeaderBytes = 4;
inline constexpr std::size_t kZoneBytes = kMaxZones * 2 + kMaxZones + kMaxZones;  // 256
inline constexpr std::size_t kMotionBytes = 5 * 4;
inline constexpr std::size_t kFrameBytes = kZoneBytes + kMotionBytes;

/// One word per field of FrameDecision, in this order.
inline constexpr std::array<const char*, 21> kDecisionWordNames{"features.group_count",
                                                                "features.has_target",
                                                                "features.target_index",
                                                                "target.min_distance_mm",
                                                                "target.pixel_count",
                                                                "target.top_row",
                                                                "target.bottom_row",
                                                                "target.left_col",
                                                                "target.right_col",
                                                                "target.mean_row",
                                                                "target.mean_col",
                                                                "command.vx",
                                                                "command.vz",
                                                                "command.turn_raw",
                                                                "command.turn_out",
                                                                "command.branch",
                                                                "command.dead_end",
                                                                "setpoint.vx_mps",
                                                                "setpoint.vy_mps",
                                                                "setpoint.z_m",
                                                                "setpoint.yaw_rate_dps"};
inline constexpr std::size_t kDecisionWords = kDecisionWordNames.size();
inline constexpr std::size_t kDecisionBytes = kDecisionWords * 4;

/// True for the words that hold a float's bit pattern (for diagnostics only).
[[nodiscard]] constexpr bool decision_word_is_float(std::size_t i) noexcept {
  return i == 9 || i == 10 || (i >= 11 && i <= 14) || i >= 17;
}

constexpr void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v >> 16);
  p[3] = static_cast<std::uint8_t>(v >> 24);
}

[[nodiscard]] constexpr std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

/// Writes a 4-word file header.
constexpr void put_file_header(std::uint8_t* p, std::uint32_t magic, std::uint32_t w2,
                               std::uint32_t w3) noexcept {
  put_u32(p, magic);
  put_u32(p + 4, kFormatVersion);
  put_u32(p + 8, w2);
  put_u32(p + 12, w3);
}

/// Serialises one frame into kFrameBytes bytes.
constexpr void encode_frame(const DepthFrame& f, std::uint8_t* p) noexcept {
  for (std::size_t i = 0; i < kMaxZones; ++i) {
    const auto d = static_cast<std::uint16_t>(f.distance_mm[i]);
    p[2 * i] = static_cast<std::uint8_t>(d);
    p[2 * i + 1] = static_cast<std::uint8_t>(d >> 8);
    p[2 * kMaxZones + i] = f.nb_target[i];
    p[3 * kMaxZones + i] = f.status[i];
  }
}

/// Inverse of encode_frame; `width` is 4 or 8 (anything else is treated as 8).
constexpr void decode_frame(const std::uint8_t* p, std::uint32_t width, DepthFrame* f) noexcept {
  f->resolution = width == 4 ? Resolution::k4x4 : Resolution::k8x8;
  for (std::size_t i = 0; i < kMaxZones; ++i) {
    const auto d = static_cast<std::uint16_t>(p[2 * i] | (p[2 * i + 1] << 8));
    f->distance_mm[i] = static_cast<std::int16_t>(d);
    f->nb_target[i] = p[2 * kMaxZones + i];
    f->status[i] = p[3 * kMaxZones + i];
  }
}

[[nodiscard]] constexpr std::uint32_t float_word(float v) noexcept {
  return std::bit_cast<std::uint32_t>(v);
}

/// The fields of `d` as kDecisionWords words, in the order of kDecisionWordNames.
constexpr void decision_words(const FrameDecision& d,
                              std::array<std::uint32_t, kDecisionWords>* w) noexcept {
  const FrameFeatures& ft = d.features;
  const ZoneGroup& t = ft.target;
  *w = {ft.group_count,
        ft.has_target ? 1u : 0u,
        ft.target_index,
        static_cast<std::uint32_t>(static_cast<std::int32_t>(t.min_distance_mm)),
        t.pixel_count,
        t.top_row,
        t.bottom_row,
        t.left_col,
        t.right_col,
        float_word(t.mean_row),
        float_word(t.mean_col),
        float_word(d.command.vx),
        float_word(d.command.vz),
        float_word(d.command.turn_raw),
        float_word(d.command.turn_out),
        static_cast<std::uint32_t>(d.command.branch),
        d.command.dead_end ? 1u : 0u,
        float_word(d.setpoint.vx_mps),
        float_word(d.setpoint.vy_mps),
        float_word(d.setpoint.z_m),
        float_word(d.setpoint.yaw_rate_dps)};
}

/// Serialises one decision into kDecisionBytes bytes.
constexpr void encode_decision(const FrameDecision& d, std::uint8_t* p) noexcept {
  std::array<std::uint32_t, kDecisionWords> w{};
  decision_words(d, &w);
  for (std::size_t i = 0; i < kDecisionWords; ++i) put_u32(p + 4 * i, w[i]);
}

/// The state estimate after the frame's zones (kMotionBytes).
constexpr void encode_motion(const MotionEstimate& m, std::uint8_t* p) noexcept {
  p += kZoneBytes;
  put_u32(p, std::bit_cast<std::uint32_t>(m.vx_mps));
  put_u32(p + 4, std::bit_cast<std::uint32_t>(m.vy_mps));
  put_u32(p + 8, std::bit_cast<std::uint32_t>(m.yaw_rate_dps));
  put_u32(p + 12, std::bit_cast<std::uint32_t>(m.height_m));
  put_u32(p + 16, std::bit_cast<std::uint32_t>(m.pitch_deg));
}
constexpr void decode_motion(const std::uint8_t* p, MotionEstimate* m) noexcept {
  p += kZoneBytes;
  m->vx_mps = std::bit_cast<float>(get_u32(p));
  m->vy_mps = std::bit_cast<float>(get_u32(p + 4));
  m->yaw_rate_dps = std::bit_cast<float>(get_u32(p + 8));
  m->height_m = std::bit_cast<float>(get_u32(p + 12));
  m->pitch_deg = std::bit_cast<float>(get_u32(p + 16));
}

/// A tofpilot decision as kDecisionWords words: the 13 free distances, the chosen heading,
/// turning on the spot, the speed limit, the nearest point, the setpoint.
static_assert(TofpilotDecision::kHeadings + 4 + 4 == kDecisionWords);
constexpr void encode_tofpilot_decision(const TofpilotDecision& d, std::uint8_t* p) noexcept {
  std::size_t i = 0;
  for (const float f : d.free_m) put_u32(p + 4 * i++, float_word(f));
  put_u32(p + 4 * i++, static_cast<std::uint32_t>(static_cast<std::int32_t>(d.chosen)));
  put_u32(p + 4 * i++, d.turning_on_spot ? 1u : 0u);
  put_u32(p + 4 * i++, float_word(d.speed_limit_mps));
  put_u32(p + 4 * i++, float_word(d.nearest_m));
  put_u32(p + 4 * i++, float_word(d.setpoint.vx_mps));
  put_u32(p + 4 * i++, float_word(d.setpoint.vy_mps));
  put_u32(p + 4 * i++, float_word(d.setpoint.z_m));
  put_u32(p + 4 * i, float_word(d.setpoint.yaw_rate_dps));
}

}  // namespace tofpilot::onboard::m4bench
