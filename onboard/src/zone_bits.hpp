// SPDX-License-Identifier: Apache-2.0
// Private bit helpers of the core. Written so GCC maps them to single Cortex-M4 instructions
// (clz, rbit+clz) and to plain builtins on the host; no libgcc calls.
#pragma once

#include <cstdint>
#include <cstring>

namespace tofpilot::onboard::detail {

/// Index of the lowest set bit; `x` != 0.
inline unsigned lowest_bit(std::uint32_t x) noexcept {
  return static_cast<unsigned>(__builtin_ctz(x));
}
/// Index of the highest set bit; `x` != 0.
inline unsigned highest_bit(std::uint32_t x) noexcept {
  return 31u - static_cast<unsigned>(__builtin_clz(x));
}

/// Unaligned-safe 32-bit little-endian load (one `ldr` on both targets).
inline std::uint32_t load_word(const void* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace tofpilot::onboard::detail
