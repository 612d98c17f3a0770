// SPDX-License-Identifier: Apache-2.0
// What the `tofpilot sim` subcommands share (sim/apps only): the summary in text and JSON,
// the progress bar, world loading and error wording; one add_*_command per subcommand file.
#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tofpilot/sim/engine.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim::cli {

/// A one-line progress bar on stderr, redrawn at most ten times a second, only on a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  void update(double done, double total, const std::string& label);
  void finish();

 private:
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// One drone's line of `sim run --json` / `sim serve --json`; `sim_time_s` is the run's.
[[nodiscard]] nlohmann::json summary_json(const FlightSummary& s, const std::string& world,
                                          std::uint64_t seed, double vmax, double sim_time_s);
/// One drone's line of the text summary.
[[nodiscard]] std::string describe(const FlightSummary& s);
/// Configuration errors name the engine's field ("tof.rate_hz: ..."); says which option set it.
[[nodiscard]] std::string option_error(const std::string& message);
/// Loads a world; on failure prints "error: <file>:<line>: <field>: <problem>".
bool load_or_report(const std::string& name_or_path, World* out);

// The subcommands of `tofpilot sim`, one file each.
void add_run_command(CLI::App* sim, int* exit_code);
void add_sweep_command(CLI::App* sim, int* exit_code);
void add_bench_command(CLI::App* sim, int* exit_code);
void add_serve_command(CLI::App* sim, int* exit_code);
void add_worlds_command(CLI::App* sim, int* exit_code);

}  // namespace tofpilot::sim::cli
