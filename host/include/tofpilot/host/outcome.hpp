// SPDX-License-Identifier: Apache-2.0
// The one result type of per-sample operations (decoding a payload, validating a message):
// success, or the reason it failed. docs/style.md, "Errors".
#pragma once

#include <cassert>
#include <optional>
#include <utility>

namespace tofpilot {

/// Success, or an error `E` saying why not. A caller must look ([[nodiscard]]), and
/// `if (!decode(...).ok())` reads the way it works, where an optional error ("nullopt means
/// fine") read backwards. Never allocates beyond what `E` does.
template <typename E>
class [[nodiscard]] Outcome {
 public:
  /// Success.
  constexpr Outcome() noexcept = default;
  /// Failure (implicit, so that a function can `return InvalidReason::kNonFinite;`).
  constexpr Outcome(E error) noexcept(noexcept(E(std::move(error))))  // NOLINT: implicit
      : error_(std::move(error)) {}

  [[nodiscard]] constexpr bool ok() const noexcept { return !error_.has_value(); }
  /// @pre !ok()
  [[nodiscard]] constexpr const E& error() const noexcept {
    assert(error_.has_value());
    return *error_;
  }

  friend constexpr bool operator==(const Outcome&, const Outcome&) = default;

 private:
  std::optional<E> error_;
};

}  // namespace tofpilot
