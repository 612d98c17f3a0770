# SPDX-License-Identifier: Apache-2.0
foreach(t crtp_test tof_framing_test)
  tofpilot_add_gtest(SRC ${t}.cpp LINKLIBS tofpilot::bridge LABELS bridge)
endforeach()
