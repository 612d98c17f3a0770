# SPDX-License-Identifier: Apache-2.0
# cmake -DNM=<arm-none-eabi-nm> -DELF=<elf> -P check_no_alloc.cmake
# Fails when the ELF defines or references any heap allocator: malloc & co., newlib's
# reentrant variants, _sbrk, or C++ operator new/delete.
if(NOT NM OR NOT ELF)
  message(FATAL_ERROR "usage: cmake -DNM=<nm> -DELF=<elf> -P check_no_alloc.cmake")
endif()
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_no_alloc: ${NM} ${ELF} failed (${rc})")
endif()
string(REGEX MATCHALL
  "[ \t](_?(malloc|free|calloc|realloc|memalign|aligned_alloc|posix_memalign|_sbrk|sbrk)(_r)?|_malloc_r|_free_r|_calloc_r|_realloc_r|_Zn[wa][jm][^\n]*|_Zd[la]Pv[^\n]*)\n"
  found "${symbols}\n")
if(found)
  string(REPLACE "\n" "" found "${found}")
  message(FATAL_ERROR "check_no_alloc: ${ELF} contains allocator symbols:${found}")
endif()
message(STATUS "check_no_alloc: no malloc/free/_sbrk/operator new/delete in ${ELF}")
