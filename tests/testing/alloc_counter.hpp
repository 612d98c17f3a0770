// SPDX-License-Identifier: Apache-2.0
// Counts heap allocations made by this thread: every global operator new (replaced here) and,
// in executables linked with tofpilot_count_malloc(), every malloc/calloc/realloc of code
// linked statically into them (the tofpilot libraries). Used by *_no_alloc tests.
#pragma once

#include <cstddef>

namespace tofpilot::testing {

/// Allocations this thread has made since the program started.
[[nodiscard]] std::size_t allocation_count() noexcept;

/// Adds one to the count (for the malloc wrappers).
void note_allocation() noexcept;

/// RAII scope: `count()` is the number of allocations since construction.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  [[nodiscard]] std::size_t count() const noexcept { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

}  // namespace tofpilot::testing
