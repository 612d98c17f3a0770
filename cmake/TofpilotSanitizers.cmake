# SPDX-License-Identifier: Apache-2.0
# TOFPILOT_SANITIZER="address,undefined" instruments every host target.
if(TOFPILOT_SANITIZER)
  if(TOFPILOT_ONBOARD_ONLY)
    message(FATAL_ERROR "TOFPILOT_SANITIZER is for host builds, not TOFPILOT_ONBOARD_ONLY")
  endif()
  add_compile_options(-fsanitize=${TOFPILOT_SANITIZER} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${TOFPILOT_SANITIZER})
  add_compile_definitions(TOFPILOT_SANITIZED=1)
endif()

# libFuzzer's coverage in every library the fuzzers link, not only in each fuzzer's own file:
# without it the fuzzers saw 14 (CRTP) and 97 (client) edges and fuzzed the parsers blind.
if(TOFPILOT_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
