// SPDX-License-Identifier: Apache-2.0
// The four writer/reader vendor combinations every cross-vendor test runs.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "tofpilot/dds/participant.hpp"

namespace tofpilot::dds::testing {

struct VendorPair {
  Vendor writer;
  Vendor reader;
};

inline std::string vendor_pair_name(const ::testing::TestParamInfo<VendorPair>& info) {
  return std::string(to_string(info.param.writer)) + "_to_" +
         std::string(to_string(info.param.reader));
}

inline auto all_vendor_pairs() {
  return ::testing::Values(VendorPair{Vendor::kFastDds, Vendor::kFastDds},
                           VendorPair{Vendor::kFastDds, Vendor::kCyclone},
                           VendorPair{Vendor::kCyclone, Vendor::kFastDds},
                           VendorPair{Vendor::kCyclone, Vendor::kCyclone});
}

}  // namespace tofpilot::dds::testing
