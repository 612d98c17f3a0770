// SPDX-License-Identifier: Apache-2.0
// Counting wrappers for malloc & co. Only linked into executables that also get
// -Wl,--wrap=malloc,... (tofpilot_count_malloc() in tests/CMakeLists.txt).
#include <cstddef>

#include "testing/alloc_counter.hpp"

// Linked with -Wl,--wrap=malloc etc. (see tofpilot_count_malloc in tests/CMakeLists.txt).
extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
void* __wrap_malloc(std::size_t size) {
  tofpilot::testing::note_allocation();
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  tofpilot::testing::note_allocation();
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {
  tofpilot::testing::note_allocation();
  return __real_realloc(p, size);
}
}
