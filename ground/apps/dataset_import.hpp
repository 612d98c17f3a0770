// SPDX-License-Identifier: Apache-2.0
// `tofpilot import-dataset`: one record of the Matrix ToF flight dataset (docs/dataset.md in
// ../shared) as tofpilot topics in an MCAP file (docs/recording.md):
//   state_ToF.csv              -> tofpilot/depth     DepthFrame, seq = frame index
//   state_Crazyflie_group00/01 -> tofpilot/state     DroneState (pitch sign fixed, body velocity)
//   state_Vicon.csv            -> tofpilot/truth     DroneState of "Drone" (the panel "Surface"
//                                                    as drone_id 0), Vicon frame
//   golden CSV (if found)      -> tofpilot/decision  the original firmware's decision per frame
// Times are the record's own clock (ms, Crazyflie uptime) in ns, as log and publish time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "tofpilot/dataset/csv_table.hpp"
#include "tofpilot/ground/mcap.hpp"

namespace tofpilot::ground::cli {

/// Bad input: names the file and line.
using DatasetError = dataset::DatasetError;

struct DatasetImportOptions {
  std::filesystem::path record;  ///< e.g. ../shared/datasets/matrix_tof/Object/O4
  std::filesystem::path output;
  std::uint16_t drone_id = 1;
  /// true: every state says flying (the golden files were computed as if flying for every
  /// frame, so avoid then decides on every frame); false: below 0.2 m is landed.
  bool always_flying = true;
  /// The dataset has no battery log: this voltage is written (nominal 1S LiPo).
  float battery_v = 3.7f;
  /// The golden decisions: empty = look for ../matrix_tof_golden/<Group>/<Record>.csv beside
  /// the dataset; "-" = none.
  std::string golden;
  mcap::Compression compression = mcap::Compression::kZstd;
};

struct DatasetImportReport {
  std::map<std::string, std::uint64_t> messages;  ///< per topic
  std::filesystem::path golden;                   ///< the golden file used (empty: none)
  double duration_s = 0;
};

/// @throws DatasetError (bad or missing input, naming file and line), mcap::McapError.
DatasetImportReport import_dataset(const DatasetImportOptions& options);

}  // namespace tofpilot::ground::cli
