# SPDX-License-Identifier: Apache-2.0
# tofpilot_warnings(<target>): the project's warning set, errors with TOFPILOT_WERROR.
function(tofpilot_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wimplicit-fallthrough)
  if(TOFPILOT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
