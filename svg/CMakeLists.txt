# SPDX-License-Identifier: Apache-2.0
# tofpilot::svg — the SVG writer every plot uses (escaping, numbers, elements, axis steps,
# colour map).
add_library(tofpilot_svg STATIC src/svg.cpp)
add_library(tofpilot::svg ALIAS tofpilot_svg)
target_include_directories(tofpilot_svg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_svg PRIVATE tofpilot::host)
tofpilot_warnings(tofpilot_svg)

if(TOFPILOT_BUILD_TESTING)
  tofpilot_add_test(SRC test/svg_test.cpp LINKLIBS tofpilot::svg tofpilot::testing)
endif()
