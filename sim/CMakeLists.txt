# SPDX-License-Identifier: Apache-2.0
# tofpilot::sim: worlds, the drone model, VL53L5CX emulation and the lockstep engine.
add_library(tofpilot_sim STATIC
  src/drone_model.cpp
  src/emulated_crazyflie.cpp
  src/engine.cpp
  src/geometry.cpp
  src/paper_controller.cpp
  src/runner.cpp
  src/scene.cpp
  src/tof_emulator.cpp
  src/world_loader.cpp
  src/plot.cpp)
add_library(tofpilot::sim ALIAS tofpilot_sim)
target_include_directories(tofpilot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_sim PUBLIC tofpilot::onboard tofpilot::onboard_service tofpilot::idl
                     tofpilot::bridge
                     PRIVATE yaml-cpp)
target_compile_definitions(tofpilot_sim PRIVATE
  TOFPILOT_SIM_WORLDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/worlds")
tofpilot_warnings(tofpilot_sim)
