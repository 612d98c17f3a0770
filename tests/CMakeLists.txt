# SPDX-License-Identifier: Apache-2.0
# Cross-component tests and shared test helpers (tofpilot::testing).
add_library(tofpilot_testing STATIC testing/alloc_counter.cpp testing/reference_features.cpp)
add_library(tofpilot::testing ALIAS tofpilot_testing)
target_include_directories(tofpilot_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_testing PUBLIC tofpilot::onboard)
tofpilot_warnings(tofpilot_testing)

# Makes malloc/calloc/realloc calls from statically linked code count in
# tofpilot::testing::allocation_count().
function(tofpilot_count_malloc target)
  target_sources(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests/testing/malloc_wrap.cpp)
  target_link_options(${target} PRIVATE
    -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
endfunction()
