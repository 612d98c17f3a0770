# SPDX-License-Identifier: Apache-2.0
# tofpilot::world — the worlds drones fly in: plane geometry, the world format
# (docs/world-format.md) and its loader, the bundled worlds in worlds/, and the floor plan with
# trajectories as SVG.
add_library(tofpilot_world STATIC src/geometry.cpp src/world_loader.cpp src/floor_plan.cpp
                           src/room_generator.cpp)
add_library(tofpilot::world ALIAS tofpilot_world)
target_include_directories(tofpilot_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_world PUBLIC cxx_std_20)
target_link_libraries(tofpilot_world PUBLIC tofpilot::host PRIVATE tofpilot::svg yaml-cpp)
target_compile_definitions(tofpilot_world PRIVATE
  TOFPILOT_SIM_WORLDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/worlds")
tofpilot_warnings(tofpilot_world)

if(TOFPILOT_BUILD_TESTING)
  tofpilot_add_test(SRC test/geometry_test.cpp LINKLIBS tofpilot::world)
  tofpilot_add_test(SRC test/world_loader_test.cpp LINKLIBS tofpilot::world)
  tofpilot_add_test(SRC test/room_generator_test.cpp LINKLIBS tofpilot::world)
  tofpilot_add_test(SRC test/floor_plan_test.cpp LINKLIBS tofpilot::world tofpilot::svg
                    tofpilot::testing)
endif()
