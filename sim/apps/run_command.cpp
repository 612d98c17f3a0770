// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim run`: fly drones in a world with the paper policy, print or plot the flights.
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "sim_cli.hpp"

#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/runner.hpp"

namespace tofpilot::sim::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;
using host::write_file;

struct RunArgs {
  std::string world;
  double vmax = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t seed = 7;
  int drones = 1;
  double duration = std::numeric_limits<double>::quiet_NaN();
  double cruise_height = std::numeric_limits<double>::quiet_NaN();
  std::string steering = "world";
  std::string positioning = "world";
  std::string swarm_guard = "on";
  std::string policy = "paper";
  std::string plot;
  std::string colour_by = "speed";
  bool json = false;
  bool ideal_sensor = false;
  int zones = 8;
  double tof_hz = std::numeric_limits<double>::quiet_NaN();
};

int run_run(const RunArgs& a) {
  World world;
  if (!load_or_report(a.world, &world)) return kExitUsage;
  RunOptions options;
  if (!std::isnan(a.vmax)) options.vmax_mps = a.vmax;
  if (!std::isnan(a.duration)) options.duration_s = a.duration;
  if (!std::isnan(a.cruise_height)) options.cruise_height_m = a.cruise_height;
  if (a.steering != "world") options.steering = a.steering == "on";
  if (a.positioning != "world") options.absolute_positioning = a.positioning == "absolute";
  options.swarm_guard = a.swarm_guard == "on";
  (void)avoid::parse_policy(a.policy, &options.policy);  // checked by the option
  options.seed = a.seed;
  options.drones = a.drones;
  options.realistic_sensor = !a.ideal_sensor;
  options.tof_zones_per_side = a.zones;
  options.tof_rate_hz = std::isnan(a.tof_hz) ? (a.zones == 4 ? 60.0 : 15.0) : a.tof_hz;
  RunResult result;
  try {
    ProgressBar bar(!a.json);
    result = run_paper_flight(world, options, [&](double t, double total) {
      bar.update(t, total, fixed(t, 0) + " / " + fixed(total, 0) + " s simulated");
    });
  } catch (const ConfigError& e) {
    std::cerr << "error: " << option_error(e.what()) << "\n";
    return kExitUsage;
  }
  const double vmax = options.vmax_mps.value_or(world.run.vmax_mps);
  if (a.json) {
    for (const auto& s : result.summaries)
      std::cout << summary_json(s, world.name, a.seed, vmax, result.sim_time_s).dump() << "\n";
  } else {
    std::cout << "world " << world.name << ": " << result.summaries.size() << " drone(s), vmax "
              << fixed(vmax, 2) << " m/s, seed " << a.seed << "; " << fixed(result.sim_time_s, 1)
              << " s simulated in " << fixed(result.wall_time_s, 2) << " s ("
              << fixed(result.sim_time_s / std::max(result.wall_time_s, 1e-9), 0)
              << "x real time)\n";
    for (const auto& s : result.summaries) std::cout << describe(s) << "\n";
  }
  if (!a.plot.empty()) {
    TrajectoryPlotOptions po;
    po.colour_by = a.colour_by == "time" ? TrajectoryPlotOptions::ColourBy::kTime
                                         : TrajectoryPlotOptions::ColourBy::kSpeed;
    po.title = world.name + ": vmax " + fixed(vmax, 1) + " m/s, seed " + std::to_string(a.seed);
    if (!write_file(a.plot, render_trajectory_svg(world, result.tracks, po), std::cerr)) {
      return kExitRuntime;
    }
    if (!a.json) std::cout << "plot written to " << a.plot << "\n";
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App* sim, int* exit_code) {
  auto run_args = std::make_shared<RunArgs>();
  CLI::App* run = sim->add_subcommand(
      "run",
      "Fly drones in a world (the paper policy, or --policy tofpilot); a summary per drone.\n"
      "Worlds: a bundled name (see 'tofpilot sim worlds'), room:<seed> for a generated room, or a "
      "YAML file (docs/world-format.md).");
  run->add_option("--world", run_args->world,
                  "World: a bundled name, room:<seed> (a generated room) or a YAML file")
      ->required();
  run->add_option("--vmax", run_args->vmax, "Maximum forward speed in m/s (default: the world's)")
      ->check(CLI::Range(0.05, 5.0));
  run->add_option("--seed", run_args->seed, "Seed of every random source")->capture_default_str();
  run->add_option("--drones", run_args->drones, "Number of drones (one per world spawn)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  run->add_option("--duration", run_args->duration,
                  "Flight time in s before the drones land (default: the world's)")
      ->check(CLI::Range(1.0, 86400.0));
  run->add_option("--cruise-height", run_args->cruise_height,
                  "Cruise height in m (default: the world's)")
      ->check(CLI::Range(0.2, 1.2));
  run->add_option("--steering", run_args->steering, "on, off or world (the world's setting)")
      ->check(CLI::IsMember({"on", "off", "world"}))
      ->capture_default_str();
  run->add_option("--positioning", run_args->positioning,
                  "flow (flow deck: the position drifts), absolute (Lighthouse-like: what "
                  "swarms need to keep apart) or world (the world's setting)")
      ->check(CLI::IsMember({"flow", "absolute", "world"}))
      ->capture_default_str();
  run->add_option("--swarm-guard", run_args->swarm_guard,
                  "on: drones keep apart using each other's reported positions; off: the paper "
                  "policy alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  run->add_option("--policy", run_args->policy,
                  "paper: the paper's decision tree, frame-exact; tofpilot: remembers what it "
                  "saw, flies at a speed it can stop at (docs/onboard.md)")
      ->check(CLI::IsMember({"paper", "tofpilot"}))
      ->capture_default_str();
  run->add_option("--plot", run_args->plot, "Write an SVG floor plan with the trajectories");
  run->add_option("--colour-by", run_args->colour_by,
                  "Trajectory colour in the plot: speed or time")
      ->check(CLI::IsMember({"speed", "time"}))
      ->capture_default_str();
  run->add_flag("--json", run_args->json, "One JSON object per drone on stdout (no progress bar)");
  run->add_option("--zones", run_args->zones, "ToF zones per side: 8 (8x8) or 4 (4x4)")
      ->check(CLI::IsMember({4, 8}))
      ->capture_default_str();
  run->add_option("--tof-hz", run_args->tof_hz,
                  "ToF frame rate in Hz (default 15 at 8x8, 60 at 4x4; must divide 300)");
  run->add_flag("--ideal-sensor", run_args->ideal_sensor,
                "Exact distances, every hit valid (isolates the policy from sensor effects)");
  run->callback([run_args, exit_code] { *exit_code = run_run(*run_args); });
}

}  // namespace tofpilot::sim::cli
