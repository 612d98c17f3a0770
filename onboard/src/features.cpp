// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/features.hpp"

#include <cstdint>

#include "zone_bits.hpp"

namespace tofpilot::onboard {
namespace {

using detail::highest_bit;
using detail::load_word;
using detail::lowest_bit;

#if defined(__ARM_FEATURE_SIMD32) && defined(__thumb2__)
// ---- Cortex-M4 path: DSP byte/halfword SIMD. Each asm block sets the GE flags and reads them
// back (mrs APSR: GE[3:0] in bits 16..19) itself, so the compiler never has to track them.

// Bits 16..19 (lane order) set <=> zone has nb_target == 1 and status 5 or 9; other bits junk.
[[gnu::always_inline]] inline std::uint32_t valid_ge(std::uint32_t status4, std::uint32_t targets4,
                                                     std::uint32_t ones,
                                                     std::uint32_t zero) noexcept {
  std::uint32_t x, y, ge;
  __asm__(
      "eor %[x], %[s], #0x05050505\n\t"  // valid statuses -> 0x00 / 0x0C
      "eor %[y], %[x], #0x0C0C0C0C\n\t"  //               -> 0x0C / 0x00
      "usub8 %[x], %[x], %[ones]\n\t"    // GE: x != 0
      "sel %[x], %[y], %[zero]\n\t"      // 0 <=> x == 0 or y == 0
      "eor %[y], %[n], %[ones]\n\t"      // 0 <=> nb_target == 1
      "orr %[x], %[x], %[y]\n\t"
      "usub8 %[x], %[zero], %[x]\n\t"  // GE: lane == 0
      "mrs %[ge], APSR"
      : [x] "=&r"(x), [y] "=&r"(y), [ge] "=r"(ge)
      : [s] "r"(status4), [n] "r"(targets4), [ones] "r"(ones), [zero] "r"(zero)
      : "cc");
  return ge;
}

// Bits 16..19 (lane order) set <=> distance (as uint16, so negatives are far) <= limit.
[[gnu::always_inline]] inline std::uint32_t near_ge(std::uint32_t d01, std::uint32_t d23,
                                                    std::uint32_t limit_lanes) noexcept {
  std::uint32_t even, odd, ge_even, ge_odd;
  __asm__(
      "pkhbt %[e], %[d01], %[d23], lsl #16\n\t"  // (d0, d2)
      "pkhtb %[o], %[d23], %[d01], asr #16\n\t"  // (d1, d3)
      "usub16 %[e], %[lim], %[e]\n\t"            // GE[1:0] = d0 <= limit, GE[3:2] = d2 <= limit
      "mrs %[ge], APSR\n\t"
      "usub16 %[o], %[lim], %[o]\n\t"  // GE[1:0] = d1 <= limit, GE[3:2] = d3 <= limit
      "mrs %[go], APSR"
      : [e] "=&r"(even), [o] "=&r"(odd), [ge] "=&r"(ge_even), [go] "=r"(ge_odd)
      : [d01] "r"(d01), [d23] "r"(d23), [lim] "r"(limit_lanes)
      : "cc");
  return (ge_even & 0x50000u) | (ge_odd & 0xA0000u);  // zone 0, 1, 2, 3 -> bit 16, 17, 18, 19
}

// Occupancy of zones first..first+3 as bits 16..19.
[[gnu::always_inline]] inline std::uint32_t occupied_nibble16(const DepthFrame& f, unsigned first,
                                                              std::uint32_t limit_lanes,
                                                              std::uint32_t ones,
                                                              std::uint32_t zero) noexcept {
  const std::uint32_t targets = load_word(&f.nb_target[first]);
  // No target in any of the 4 zones: 34 % of the dataset's words; the rest fall through.
  if (__builtin_expect(targets == 0, 0)) return 0;
  const std::uint32_t valid = valid_ge(load_word(&f.status[first]), targets, ones, zero);
  if (__builtin_expect((valid & 0xF0000u) == 0, 0)) return 0;
  return valid & near_ge(load_word(&f.distance_mm[first]), load_word(&f.distance_mm[first + 2]),
                         limit_lanes);
}

// Occupancy of the 32 zones starting at `first` (0 or 32): bit j = zone first + j.
inline std::uint32_t occupancy_half(const DepthFrame& f, unsigned first,
                                    std::uint32_t occupied_max_mm) noexcept {
  const std::uint32_t limit_lanes =
      (occupied_max_mm > 0x7FFFu ? 0x7FFFu : occupied_max_mm) * 0x00010001u;
  // The SIMD constants in registers for all eight words (GCC would rebuild them per word).
  std::uint32_t ones = 0x01010101u;
  std::uint32_t zero = 0;
  __asm__("" : "+r"(ones), "+r"(zero));
  std::uint32_t bits = 0;
#pragma GCC unroll 8
  for (unsigned w = 0; w < 8; ++w) {
    const std::uint32_t n = occupied_nibble16(f, first + 4 * w, limit_lanes, ones, zero);
    bits |= w < 4 ? n >> (16 - 4 * w) : n << (4 * w - 16);
  }
  return bits;
}

#else
// ---- Portable path (host): the same result with plain 32-bit arithmetic.

// Occupancy of zones 4k..4k+3 as a nibble in the order (z0, z2, z1, z3), bit 0 first; see
// unpermute_nibbles(). Conditions: nb_target == 1, status in {5, 9}, 0 <= distance <= limit.
// Word-parallel, one byte lane per zone, with early exits for the common words without any
// target (34 % of the dataset) or without a valid zone.
inline std::uint32_t occupied_nibble(const DepthFrame& f, unsigned first,
                                     std::uint32_t near_limit) noexcept {
  const std::uint32_t targets = load_word(&f.nb_target[first]);
  if (targets == 0) return 0;
  // status ^ 5 maps the valid statuses 5 and 9 to 0x00 and 0x0C and nothing else to either;
  // (x & ~8) ^ (bit 3 of x moved to bit 2) is zero exactly for those two values.
  const std::uint32_t x = load_word(&f.status[first]) ^ 0x05050505u;
  const std::uint32_t bad =
      ((x & 0xF7F7F7F7u) ^ ((x >> 1) & 0x04040404u)) | (targets ^ 0x01010101u);
  // Zero-byte test without cross-lane carries: bit 7 of a lane set <=> the lane is zero.
  const std::uint32_t valid = ~(((bad & 0x7F7F7F7Fu) + 0x7F7F7F7Fu) | bad) & 0x80808080u;
  if (valid == 0) return 0;
  // (distance | 0x8000) - (limit + 1) has bit 15 set exactly when distance > limit and never
  // borrows across the 16-bit lanes; OR-ing the distance also marks negative distances.
  const std::uint32_t d01 = load_word(&f.distance_mm[first]);
  const std::uint32_t d23 = load_word(&f.distance_mm[first + 2]);
  const std::uint32_t far01 = ((d01 | 0x80008000u) - near_limit) | d01;  // z0 @15, z1 @31
  const std::uint32_t far23 = ((d23 | 0x80008000u) - near_limit) | d23;  // z2 @15, z3 @31
  const std::uint32_t far = (far23 & 0x80008000u) | ((far01 & 0x80008000u) >> 1);
  // Both multiplications gather four flags into bits 28..31 as (z0, z2, z1, z3); their
  // partial products never collide, so there are no carries:
  //   valid bits 7, 23, 15, 31 times 2^21 + 2^6 + 2^15 + 1,
  //   far bits 14, 15, 30, 31 times 2^14 + 1.
  return ((valid * 0x00208041u) & ~(far * 0x00004001u)) >> 28;
}

// Nibbles (z0, z2, z1, z3) -> (z0, z1, z2, z3): swap bits 1 and 2 of every nibble.
constexpr std::uint32_t unpermute_nibbles(std::uint32_t m) noexcept {
  const std::uint32_t t = ((m >> 1) ^ m) & 0x22222222u;
  return m ^ (t | (t << 1));
}

// Occupancy of the 32 zones starting at `first` (0 or 32): bit j = zone first + j.
inline std::uint32_t occupancy_half(const DepthFrame& f, unsigned first,
                                    std::uint32_t occupied_max_mm) noexcept {
  const std::uint32_t limit = occupied_max_mm > 0x7FFFu ? 0x7FFFu : occupied_max_mm;
  const std::uint32_t near_limit = (limit + 1) * 0x00010001u;  // (limit + 1) in both lanes
  std::uint32_t bits = 0;
#pragma GCC unroll 8
  for (unsigned k = 0; k < 8; ++k) bits |= occupied_nibble(f, first + 4 * k, near_limit) << (4 * k);
  return unpermute_nibbles(bits);
}
#endif

constexpr std::uint32_t kNotCol0 = 0xFEFEFEFEu;  // cells that may receive a left neighbour
constexpr std::uint32_t kNotCol7 = 0x7F7F7F7Fu;

// Where a dilation may land: the island's own zones, and those of them that may receive a
// neighbour from the left (not column 0) or from the right (not column 7). Precomputing
// these masks makes the horizontal step free of its wrap-around masks.
struct GrowMasks {
  ZoneMask any, from_left, from_right;
};

[[gnu::always_inline]] inline GrowMasks grow_masks(ZoneMask within) noexcept {
  return {within,
          {within.lo & kNotCol0, within.hi & kNotCol0},
          {within.lo & kNotCol7, within.hi & kNotCol7}};
}

// One 3x3 dilation of (lo, hi), clipped to the masks: vertical first, then horizontal.
[[gnu::always_inline]] inline void grow(std::uint32_t* lo, std::uint32_t* hi,
                                        const GrowMasks& m) noexcept {
  const std::uint32_t v_lo = *lo | (*lo << 8) | (*lo >> 8) | (*hi << 24);
  const std::uint32_t v_hi = *hi | (*hi << 8) | (*hi >> 8) | (*lo >> 24);
  *lo = (v_lo & m.any.lo) | ((v_lo << 1) & m.from_left.lo) | ((v_lo >> 1) & m.from_right.lo);
  *hi = (v_hi & m.any.hi) | ((v_hi << 1) & m.from_left.hi) | ((v_hi >> 1) & m.from_right.hi);
}

// Grows `seed` within `within` until it stops changing: the 8-connected island(s) of
// `within` that touch `seed`. Bit-parallel, one 3x3 dilation per round.
[[gnu::always_inline]] inline ZoneMask flood(ZoneMask seed, ZoneMask within) noexcept {
  const GrowMasks m = grow_masks(within);
  std::uint32_t lo = seed.lo;
  std::uint32_t hi = seed.hi;
  // Two rounds per check: the fixed point is the same, and the loop carries no copies.
  for (;;) {
    std::uint32_t a_lo = lo;
    std::uint32_t a_hi = hi;
    grow(&a_lo, &a_hi, m);
    if (a_lo == lo && a_hi == hi) return {lo, hi};
    lo = a_lo;
    hi = a_hi;
    grow(&lo, &hi, m);
    if (a_lo == lo && a_hi == hi) return {lo, hi};
  }
}

// Portable SWAR popcount (no libgcc call on the M4).
inline unsigned popcount(std::uint32_t x) noexcept {
  x = x - ((x >> 1) & 0x55555555u);
  x = (x & 0x33333333u) + ((x >> 2) & 0x33333333u);
  x = (x + (x >> 4)) & 0x0F0F0F0Fu;
  return (x * 0x01010101u) >> 24;
}

// Islands of `occupied` in raster order of their first zone; the first `cap` are written to
// `masks`. Returns the number of islands (uncapped).
template <typename Mask>
[[gnu::always_inline]] inline std::uint8_t label_islands(ZoneMask occupied, std::uint8_t cap,
                                                         Mask* masks) noexcept {
  std::uint8_t total = 0;
  ZoneMask rest = occupied;
  while (!rest.empty()) {
    // The first remaining zone in raster order starts the next island.
    const ZoneMask seed = rest.lo != 0 ? ZoneMask{rest.lo & (0u - rest.lo), 0}
                                       : ZoneMask{0, rest.hi & (0u - rest.hi)};
    const ZoneMask island = flood(seed, rest);
    rest.lo &= ~island.lo;
    rest.hi &= ~island.hi;
    if (total < cap) {
      masks[total].lo = island.lo;
      masks[total].hi = island.hi;
    }
    ++total;
  }
  return total;
}

inline bool has_two_bits(ZoneMask m) noexcept {
  // More than one bit: one half has two, or both halves have one.
  return ((m.lo & (m.lo - 1)) | (m.hi & (m.hi - 1))) != 0 || (m.lo != 0 && m.hi != 0);
}

// Smallest distance of the zones in `bits` (bit j = dist[j]), or `best` if that is smaller.
// Walks the bit-reversed mask with clz, so each zone costs clz, load, min and clear only.
[[gnu::always_inline]] inline std::uint32_t min_in(std::uint32_t bits, const std::int16_t* dist,
                                                   std::uint32_t best) noexcept {
  // Two zones per loop test: the loop branch is an eighth of the per-zone cost.
  for (std::uint32_t rev = detail::reverse_bits(bits); rev != 0;) {
    auto zone = static_cast<unsigned>(__builtin_clz(rev));
    auto d = static_cast<std::uint32_t>(dist[zone]);
    best = d < best ? d : best;
    rev &= ~(0x80000000u >> zone);
    if (rev == 0) break;
    zone = static_cast<unsigned>(__builtin_clz(rev));
    d = static_cast<std::uint32_t>(dist[zone]);
    best = d < best ? d : best;
    rev &= ~(0x80000000u >> zone);
  }
  return best;
}

// Per row byte: low byte = zones in the row, high byte = sum of their column indices.
constexpr auto kRowStats = [] {
  std::array<std::uint16_t, 256> t{};
  for (unsigned b = 0; b < 256; ++b) {
    unsigned n = 0;
    unsigned cols = 0;
    for (unsigned c = 0; c < 8; ++c) {
      if ((b >> c) & 1u) {
        ++n;
        cols += c;
      }
    }
    t[b] = static_cast<std::uint16_t>(n | (cols << 8));
  }
  return t;
}();

}  // namespace

ZoneMask occupancy_mask(const DepthFrame& frame, std::uint16_t occupied_max_mm) noexcept {
  if (frame.resolution != Resolution::k8x8) {
    const DepthFrame expanded = to_8x8(frame);
    return {occupancy_half(expanded, 0, occupied_max_mm),
            occupancy_half(expanded, 32, occupied_max_mm)};
  }
  return {occupancy_half(frame, 0, occupied_max_mm), occupancy_half(frame, 32, occupied_max_mm)};
}

void label_groups(ZoneMask occupied, std::uint8_t cap, GroupSet* out) noexcept {
  if (cap > kMaxGroupCapacity) cap = kMaxGroupCapacity;
  out->total = label_islands(occupied, cap, out->masks.data());
  out->stored = out->total < cap ? out->total : cap;
}

std::int16_t group_min_distance_mm(ZoneMask group, const DepthFrame& frame) noexcept {
  std::uint32_t best = min_in(group.lo, frame.distance_mm.data(), 0x7FFFu);
  best = min_in(group.hi, frame.distance_mm.data() + 32, best);
  return static_cast<std::int16_t>(best);
}

namespace {

// Box, zone count and mean position of a non-empty island (no distances).
[[gnu::always_inline]] inline ZoneGroup describe_shape(ZoneMask group) noexcept {
  ZoneGroup g{};
  std::uint32_t counts = 0;   // low byte: zones, high byte: sum of columns
  std::uint32_t row_sum = 0;  // low byte: sum of rows (<= 8 * 28 = 224)
  std::uint32_t col_bits = 0;
#pragma GCC unroll 8
  for (unsigned r = 0; r < 8; ++r) {
    const std::uint32_t row = ((r < 4 ? group.lo : group.hi) >> (8 * (r & 3))) & 0xFFu;
    const std::uint32_t s = kRowStats[row];
    counts += s;
    row_sum += (s & 0xFFu) * r;
    col_bits |= row;
  }
  const std::uint32_t zones = counts & 0xFFu;
  g.top_row = static_cast<std::uint8_t>(group.lo != 0 ? lowest_bit(group.lo) / 8
                                                      : 4 + lowest_bit(group.hi) / 8);
  g.bottom_row = static_cast<std::uint8_t>(group.hi != 0 ? 4 + highest_bit(group.hi) / 8
                                                         : highest_bit(group.lo) / 8);
  g.left_col = static_cast<std::uint8_t>(lowest_bit(col_bits));
  g.right_col = static_cast<std::uint8_t>(highest_bit(col_bits));
  g.mean_row = static_cast<float>(row_sum) / static_cast<float>(zones);
  g.mean_col = static_cast<float>(counts >> 8) / static_cast<float>(zones);
  g.pixel_count = static_cast<std::uint8_t>(zones);
  return g;
}

}  // namespace

ZoneGroup describe_group(ZoneMask group, const DepthFrame& frame) noexcept {
  if (group.empty()) return ZoneGroup{};
  ZoneGroup g = describe_shape(group);
  g.min_distance_mm = group_min_distance_mm(group, frame);
  return g;
}

DepthFrame to_8x8(const DepthFrame& frame) noexcept {
  if (frame.resolution == Resolution::k8x8) return frame;
  DepthFrame out{};
  out.resolution = Resolution::k8x8;
  for (unsigned i = 0; i < kMaxZones; ++i) {
    const unsigned src = (i / 16) * 4 + (i % 8) / 2;  // row/2 * 4 + col/2
    out.distance_mm[i] = frame.distance_mm[src];
    out.nb_target[i] = frame.nb_target[src];
    out.status[i] = frame.status[src];
  }
  return out;
}

namespace {

// Stages 1-4 on an 8x8 frame; `zone_scale_shift` = 1 when it was expanded from 4x4 (then
// four 8x8 zones make one native zone).
inline void extract_8x8(const DepthFrame& f, const AvoidanceParams& params,
                        unsigned zone_scale_shift, FrameFeatures* result) noexcept {
  const ZoneMask occupied{occupancy_half(f, 0, params.occupied_max_mm),
                          occupancy_half(f, 32, params.occupied_max_mm)};

  std::uint8_t cap = params.max_groups;
  if (cap == 0) cap = 1;
  if (cap > kMaxGroupCapacity) cap = kMaxGroupCapacity;
  // Deliberately uninitialised (ZoneMask's member initialisers would cost a 128-byte memset):
  // only the first min(total, cap) entries are written and read.
  struct RawMask {
    std::uint32_t lo, hi;
  };
  RawMask islands[kMaxGroupCapacity];
  const std::uint8_t total = label_islands(occupied, cap, islands);
  const unsigned stored = total < cap ? total : cap;

  // Selection: the nearest stored island with enough zones; strict '<' keeps the first in
  // raster order on ties.
  const bool default_size_rule = zone_scale_shift == 0 && params.min_group_pixels == 2;
  // Own register for the upper half's distances: Thumb-2 has no [base, index, offset] load.
  const std::int16_t* upper_distances = f.distance_mm.data() + 32;
  __asm__("" : "+r"(upper_distances));
  FrameFeatures& out = *result;
  out.has_target = false;
  out.target_index = 0;
  std::uint32_t best_mm = 0x8000u;  // above any valid distance
  unsigned best = 0;
  for (unsigned k = 0; k < stored; ++k) {
    const ZoneMask island{islands[k].lo, islands[k].hi};
    bool big_enough;
    if (default_size_rule) {
      big_enough = has_two_bits(island);
    } else {
      const unsigned zones = (popcount(island.lo) + popcount(island.hi)) >> (2 * zone_scale_shift);
      big_enough = zones >= params.min_group_pixels;
    }
    if (!big_enough) continue;
    std::uint32_t d = min_in(island.lo, f.distance_mm.data(), best_mm);
    d = min_in(island.hi, upper_distances, d);
    if (d < best_mm) {
      best_mm = d;
      best = k;
      out.has_target = true;
    }
  }
  out.group_count = total;
  if (out.has_target) {
    out.target_index = static_cast<std::uint8_t>(best);
    out.target = describe_shape(ZoneMask{islands[best].lo, islands[best].hi});
    out.target.min_distance_mm = static_cast<std::int16_t>(best_mm);
    out.target.pixel_count =
        static_cast<std::uint8_t>(out.target.pixel_count >> (2 * zone_scale_shift));
  } else {
    out.target = ZoneGroup{};
  }
}

// Kept out of line so the 8x8 path carries no 264-byte temporary.
[[gnu::noinline]] void extract_4x4(const DepthFrame& frame, const AvoidanceParams& params,
                                   FrameFeatures* out) noexcept {
  extract_8x8(to_8x8(frame), params, 1, out);
}

}  // namespace

void extract_features(const DepthFrame& frame, const AvoidanceParams& params,
                      FrameFeatures* out) noexcept {
  if (frame.resolution != Resolution::k8x8) {
    extract_4x4(frame, params, out);
  } else {
    extract_8x8(frame, params, 0, out);
  }
}

}  // namespace tofpilot::onboard
