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

/// Bit i -> bit 31 - i (one `rbit` on the Cortex-M4).
inline std::uint32_t reverse_bits(std::uint32_t x) noexcept {
#if defined(__ARM_ARCH_7EM__) || defined(__ARM_ARCH_7M__)
  std::uint32_t r;
  __asm__("rbit %0, %1" : "=r"(r) : "r"(x));
  return r;
#else
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  return __builtin_bswap32(x);
#endif
}

/// Unaligned-safe 32-bit little-endian load (one `ldr` on both targets).
inline std::uint32_t load_word(const void* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace tofpilot::onboard::detail
