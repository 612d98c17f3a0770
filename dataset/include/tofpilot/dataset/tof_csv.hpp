// SPDX-License-Identifier: Apache-2.0
// Reader for the dataset's state_ToF.csv (65-line blocks: "<ts_ms>,0,0" then 64 zone lines
// "<distance_mm>,<nb_target>,<status>"). Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "tofpilot/host/error.hpp"
#include "tofpilot/onboard/depth_frame.hpp"

namespace tofpilot::dataset {

/// One frame of a record with where it came from.
struct TofRecordFrame {
  std::int64_t timestamp_ms = 0;
  std::size_t header_line = 0;  ///< 1-based line of the "<ts>,0,0" line
  onboard::DepthFrame frame{};
};

/// Bad input: the message names the file and the 1-based line ("A0/state_ToF.csv:66: ...").
class TofCsvError : public Error {
 public:
  using Error::Error;
};

/// Reads every frame of a state_ToF.csv, in file order. Throws TofCsvError on an unreadable
/// file, a wrong field count, a non-numeric field, a distance outside int16, nb_target or
/// status outside uint8, or a truncated last frame.
[[nodiscard]] std::vector<TofRecordFrame> read_tof_csv(const std::filesystem::path& path);

/// The same from text already in memory; `name` is used in error messages.
[[nodiscard]] std::vector<TofRecordFrame> parse_tof_csv(const std::string& text,
                                                        const std::string& name);

}  // namespace tofpilot::dataset
