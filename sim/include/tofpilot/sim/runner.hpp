// SPDX-License-Identifier: Apache-2.0
// Batch flights with the paper policy in-process: one run (`sim run`) and the speed sweep of
// the paper's reliability test (`sim sweep`).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/engine.hpp"
#include "tofpilot/sim/paper_controller.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {

/// The knobs of `sim run`; unset ones come from the world's RunDefaults.
struct RunOptions {
  std::optional<double> vmax_mps;
  std::optional<double> duration_s;  ///< flight timer (the app's ToFly)
  std::optional<double> cruise_height_m;
  std::optional<bool> steering;
  /// Absolute positioning (Lighthouse-like) instead of the flow deck; default: the world's.
  std::optional<bool> absolute_positioning;
  bool swarm_guard = true;  ///< PaperControllerConfig::swarm_guard
  avoid::Policy policy = avoid::Policy::kPaper;
  std::uint64_t seed = 7;
  int drones = 1;
  int spawn_offset = 0;
  bool realistic_sensor = true;  ///< false: ideal ToF (exact, always valid)
  int tof_zones_per_side = 8;    ///< 8 (8x8, up to 15 Hz) or 4 (4x4, up to 60 Hz)
  double tof_rate_hz = 15.0;
  /// Extra simulated time after the flight timer for landing (and the hard stop).
  double landing_margin_s = 20.0;
};

struct RunResult {
  std::vector<FlightSummary> summaries;
  std::vector<PlotTrack> tracks;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
};

/// The SimConfig and controller configuration a RunOptions stands for (for callers that drive
/// the engine themselves, e.g. over DDS).
[[nodiscard]] SimConfig make_sim_config(const World& world, const RunOptions& options);

/// The paper controller's configuration a RunOptions stands for (vmax, cruise height,
/// steering, flight timer, frame period).
[[nodiscard]] PaperControllerConfig make_controller_config(const World& world,
                                                           const RunOptions& options);

/// Flies `options.drones` drones with the paper policy until they are down or time is up.
/// `progress(sim_s, max_s)` is called about once per simulated second.
[[nodiscard]] RunResult run_paper_flight(const World& world, const RunOptions& options,
                                         const std::function<void(double, double)>& progress = {});

struct SweepOptions {
  std::vector<double> vmax_mps{0.5, 1.0, 1.5, 2.0};
  int flights = 20;  ///< per speed; flight k uses spawn k and seed base_seed + k
  int jobs = 1;      ///< worker threads
  std::uint64_t base_seed = 7;
  std::optional<double> duration_s;
  bool realistic_sensor = true;
  avoid::Policy policy = avoid::Policy::kPaper;
  /// A deterministic slice for one machine of many: flight j of the sweep (j = speed index x
  /// flights + k) belongs to shard j % shard_count. shard_index is 0-based.
  int shard_index = 0;
  int shard_count = 1;
};

/// One flight of a sweep: what the table needs, and what a shard file keeps.
struct SweepFlight {
  int speed_index = 0;  ///< into SweepOptions::vmax_mps
  int flight = 0;       ///< 0 .. flights - 1: spawn offset k, seed base_seed + k
  bool crashed = false;
  std::string crash_label;  ///< crash_label() of the summary, "" without a crash
  double flight_time_s = 0.0;
  double distance_m = 0.0;
};

/// The flights of the sweep that belong to options' shard, run in parallel on `jobs`
/// threads, in sweep order; the result does not depend on `jobs`. `progress(done, total)`
/// after each flight. A flight that throws (e.g. ConfigError for an impossible
/// configuration) stops the sweep and the exception is rethrown here once every thread has
/// finished.
[[nodiscard]] std::vector<SweepFlight> run_sweep_flights(
    const World& world, const SweepOptions& options,
    const std::function<void(int, int)>& progress = {});

/// The reliability table (one row per vmax) from every flight of the sweep, in any order (the
/// shards of a sweep together). Throws std::invalid_argument naming the first flight that is
/// missing, repeated or out of range.
[[nodiscard]] std::vector<SweepRow> summarise_sweep(const SweepOptions& options,
                                                    const std::vector<SweepFlight>& flights);

/// run_sweep_flights over the whole sweep, then summarise_sweep.
[[nodiscard]] std::vector<SweepRow> run_sweep(const World& world, const SweepOptions& options,
                                              const std::function<void(int, int)>& progress = {});

}  // namespace tofpilot::sim
