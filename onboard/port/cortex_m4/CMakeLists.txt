# SPDX-License-Identifier: Apache-2.0
# Bare-metal Cortex-M4F bench (STM32F405 / QEMU netduinoplus2) of the avoidance core, run by
# tools/m4-bench. Added by onboard/CMakeLists.txt for the cortex-m4 preset only.

# Startup and semihosting (C): the project's warning set minus the C++-only flags.
add_library(tofpilot_m4_rt OBJECT startup.c semihost.c)
set_target_properties(tofpilot_m4_rt PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                                                C_EXTENSIONS OFF)
target_compile_options(tofpilot_m4_rt PRIVATE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wcast-align -Wnull-dereference -Wimplicit-fallthrough -Wstrict-prototypes)
if(TOFPILOT_WERROR)
  target_compile_options(tofpilot_m4_rt PRIVATE -Werror)
endif()

set(TOFPILOT_M4_LINKER_SCRIPTS
  ${CMAKE_CURRENT_SOURCE_DIR}/mem_stm32f405.ld
  ${CMAKE_CURRENT_SOURCE_DIR}/m4.ld)

add_executable(tofpilot_m4_bench bench_main.cpp $<TARGET_OBJECTS:tofpilot_m4_rt>)
target_include_directories(tofpilot_m4_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_m4_bench PRIVATE tofpilot::onboard)
target_compile_options(tofpilot_m4_bench PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)
tofpilot_warnings(tofpilot_m4_bench)
target_link_options(tofpilot_m4_bench PRIVATE
  -T${CMAKE_CURRENT_SOURCE_DIR}/mem_stm32f405.ld
  -T${CMAKE_CURRENT_SOURCE_DIR}/m4.ld
  -Wl,-Map=$<TARGET_FILE_DIR:tofpilot_m4_bench>/tofpilot_m4_bench.map)
# Link with the C driver: no libstdc++ is needed (or installed) for the target, and the
# harness uses no C++ runtime (no exceptions, RTTI, new/delete or static destructors).
set_target_properties(tofpilot_m4_bench PROPERTIES
  SUFFIX ".elf"
  LINKER_LANGUAGE C
  LINK_DEPENDS "${TOFPILOT_M4_LINKER_SCRIPTS}")

# The per-frame path must not allocate: the ELF may not contain any allocator at all.
add_custom_command(TARGET tofpilot_m4_bench POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:tofpilot_m4_bench>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_alloc.cmake
  VERBATIM)
