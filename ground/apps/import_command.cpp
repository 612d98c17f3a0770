// SPDX-License-Identifier: Apache-2.0
// `tofpilot import-dataset`: one record of the flight dataset as an MCAP recording.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset_import.hpp"
#include "recording_cli.hpp"

#include "tofpilot/ground/recording.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"

namespace tofpilot::ground::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;

struct ImportArgs {
  std::string record;
  std::string output;
  int drone_id = 1;
  std::string flight_mode = "always";
  float battery_v = 3.7F;
  std::string golden;
  std::string compression = "zstd";
};

int run_import(const ImportArgs& a) {
  DatasetImportOptions o;
  o.record = a.record;
  o.output = a.output;
  o.drone_id = static_cast<std::uint16_t>(a.drone_id);
  o.always_flying = a.flight_mode == "always";
  o.battery_v = a.battery_v;
  o.golden = a.golden;
  o.compression = mcap::parse_compression(a.compression).value_or(mcap::Compression::kZstd);
  DatasetImportReport r;
  try {
    r = import_dataset(o);
  } catch (const dataset::DatasetError& e) {  // the record's fault: bad input
    std::cerr << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {  // reading or writing failed
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  std::uint64_t total = 0;
  for (const auto& [topic, n] : r.messages) {
    std::cout << topic << ": " << n << "\n";
    total += n;
  }
  std::cout << "imported " << total << " messages (" << fixed(r.duration_s, 1) << " s) into "
            << a.output
            << (r.golden.empty() ? "; no golden decisions found"
                                 : "; golden decisions from " + r.golden.string())
            << "\n";
  return 0;
}

}  // namespace

void add_import_command(CLI::App& app, int* exit_code) {
  auto da = std::make_shared<ImportArgs>();
  CLI::App* imp = app.add_subcommand(
      "import-dataset",
      "Convert one record of the Matrix ToF flight dataset (a folder with state_ToF.csv, "
      "state_Crazyflie_group00/01.csv, state_Vicon.csv) into an MCAP recording of tofpilot "
      "topics: tofpilot/depth, tofpilot/state, tofpilot/truth (Vicon), and tofpilot/decision "
      "from the golden files when they are found beside the dataset. Replayed into "
      "`tofpilot avoid`, or with `tofpilot replay --into-avoid`, it reproduces the golden "
      "decisions frame for frame.");
  imp->add_option("record", da->record,
                  "The record's folder, e.g. ../shared/datasets/matrix_tof/Object/O4")
      ->required();
  imp->add_option("-o,--output", da->output, "The MCAP file to write")->required();
  imp->add_option("--drone-id", da->drone_id, "drone_id of every message")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  imp->add_option("--flight-mode", da->flight_mode,
                  "always: every state says flying (as the golden files assume, so avoid decides "
                  "on every frame); height: landed below 0.2 m")
      ->check(CLI::IsMember({"always", "height"}))
      ->capture_default_str();
  imp->add_option("--battery-v", da->battery_v,
                  "Battery voltage written in every state (the dataset has no battery log)")
      ->check(CLI::Range(3.0F, 4.4F))
      ->capture_default_str();
  imp->add_option("--golden", da->golden,
                  "The golden decisions CSV (default: ../matrix_tof_golden/<Group>/<Record>.csv "
                  "beside the dataset, if there; '-' = none)");
  imp->add_option("--compression", da->compression, "Chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  imp->callback([da, exit_code] { *exit_code = run_import(*da); });
}

}  // namespace tofpilot::ground::cli
