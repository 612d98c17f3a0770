# SPDX-License-Identifier: Apache-2.0
# What the layout checks read: which targets are drone code, and where every target lives.
# tofpilot_drone_code(<target>): <target> is compiled for the drone (and for the host): no
# exceptions, no RTTI, and its sources and every project header they include may use only the
# standard headers in tools/onboard_allowed_headers.txt (test onboard_header_allowlist, which
# reads build/drone_code.txt).
function(tofpilot_drone_code target)
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  set_property(GLOBAL APPEND PROPERTY TOFPILOT_DRONE_TARGETS ${target})
endfunction()

# build/drone_code.txt: one line per source of a drone-side target,
# "<target>|<source>|<include directories>|<compile definitions>" (lists ;-separated).
function(tofpilot_write_drone_code_list)
  get_property(targets GLOBAL PROPERTY TOFPILOT_DRONE_TARGETS)
  set(content "")
  foreach(t IN LISTS targets)
    get_target_property(sources ${t} SOURCES)
    get_target_property(dir ${t} SOURCE_DIR)
    foreach(s IN LISTS sources)
      if(NOT IS_ABSOLUTE "${s}")
        set(s "${dir}/${s}")
      endif()
      string(APPEND content "${t}|${s}|$<JOIN:$<TARGET_PROPERTY:${t},INCLUDE_DIRECTORIES>,;>|"
                            "$<JOIN:$<TARGET_PROPERTY:${t},COMPILE_DEFINITIONS>,;>\n")
    endforeach()
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/drone_code.txt CONTENT "${content}")
endfunction()

# tofpilot_test_code(<target>): <target> is a test, fuzzer, benchmark or test tool
# (tools/check-link-graph holds it to the rules of test code). tofpilot_add_test and
# tofpilot_add_fuzzer mark theirs.
function(tofpilot_test_code target)
  set_property(TARGET ${target} PROPERTY TOFPILOT_TEST_CODE TRUE)
endfunction()

# build/targets.txt: "<target> <kind> <source directory relative to the root>" for every
# library and program the project defines, kind "test" or "product" (tools/check-link-graph
# maps targets to components with it).
function(tofpilot_write_target_dirs)
  set(content "")
  set(dirs ${PROJECT_SOURCE_DIR})
  while(dirs)
    list(POP_FRONT dirs dir)
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${dir})
    foreach(t IN LISTS targets)
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "UTILITY")
        continue()
      endif()
      get_target_property(test ${t} TOFPILOT_TEST_CODE)
      if(test)
        set(kind test)
      else()
        set(kind product)
      endif()
      string(APPEND content "${t} ${kind} ${rel}\n")
    endforeach()
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    list(APPEND dirs ${subdirs})
  endwhile()
  file(WRITE ${CMAKE_BINARY_DIR}/targets.txt "${content}")
endfunction()
