// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim bench`: the engine's real-time factor with 1, 10 and 100 drones flown by the
// paper policy in one thread, and the cost per airborne drone-second (flat = the spatial index
// works).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "sim_cli.hpp"

#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/sim/paper_controller.hpp"
#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim::cli {
namespace {

int run_bench(double sim_seconds, const std::string& world_name) {
  World world;
  try {
    world = load_world(world_name);
  } catch (const WorldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return host::kExitUsage;
  }
  constexpr int kCounts[] = {1, 10, 100};
  // Small swarms finish in milliseconds: fly them several times (from different spawns) so
  // every figure rests on a comparable amount of wall time.
  constexpr int kRepeats[] = {10, 3, 1};
  double factor[3] = {};
  double us_per_drone_s[3] = {};
  if (world.spawns.size() < 100) {
    std::cerr << "error: --world: '" << world.name << "' has " << world.spawns.size()
              << " spawns; the bench needs 100\n";
    return host::kExitUsage;
  }
  for (int k = 0; k < 3; ++k) {
    const int n = kCounts[k];
    double wall = 0.0, simulated = 0.0, airborne_s = 0.0;
    int airborne = 0, crashed = 0;
    for (int rep = 0; rep < kRepeats[k]; ++rep) {
      RunOptions options;
      options.drones = n;
      options.duration_s = sim_seconds;
      options.landing_margin_s = 0.0;
      options.spawn_offset = rep * n;
      options.seed = 7 + static_cast<std::uint64_t>(rep);
      SimConfig config = make_sim_config(world, options);
      // The paper policy sees another Crazyflie only at short range, so a dense swarm soon
      // collides; the bench keeps every drone flying (and sensing the others) instead.
      config.drone_collisions = false;
      PaperControllerConfig cc = make_controller_config(world, options);
      cc.flight_time_s = sim_seconds + 60.0;  // keep flying through the measured window
      PaperController controller(cc);
      Simulation sim(world, config, &controller);
      const auto start = std::chrono::steady_clock::now();
      sim.run();
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      simulated += sim.time_s();
      for (const auto& s : sim.summaries()) {
        airborne += s.airborne_at_end ? 1 : 0;
        crashed += s.crashed ? 1 : 0;
        airborne_s += s.flight_time_s;
      }
    }
    factor[k] = simulated / wall;
    // Per second a drone actually flew: a crashed drone costs next to nothing, so dividing by
    // all drones would flatter a large swarm with many crashes.
    us_per_drone_s[k] = wall * 1e6 / airborne_s;
    std::printf(
        "n=%-3d %3d x %6.1f s simulated in %7.3f s: %8.1fx real time, %7.1f us per "
        "airborne drone-second (%d of %d airborne at the end, %d crashed)\n",
        n, kRepeats[k], simulated / kRepeats[k], wall, factor[k], us_per_drone_s[k], airborne,
        n * kRepeats[k], crashed);
  }
  std::printf("cost per airborne drone-second vs n=1 (same run): n10=%.2fx n100=%.2fx\n",
              us_per_drone_s[1] / us_per_drone_s[0], us_per_drone_s[2] / us_per_drone_s[0]);
  std::printf("sim realtime factor: n1=%.0f n10=%.0f n100=%.1f\n", factor[0], factor[1], factor[2]);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App* sim, int* exit_code) {
  auto bench_seconds = std::make_shared<double>(60.0);
  auto bench_world = std::make_shared<std::string>("hall");
  CLI::App* bench =
      sim->add_subcommand("bench",
                          "Real-time factor for 1, 10 and 100 drones on one core. Last line:\n"
                          "  sim realtime factor: n1=<x> n10=<x> n100=<x>");
  bench->add_option("--seconds", *bench_seconds, "Simulated seconds per drone count")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  bench->add_option("--world", *bench_world, "World (needs 100 spawns)")->capture_default_str();
  bench->callback([bench_seconds, bench_world, exit_code] {
    *exit_code = run_bench(*bench_seconds, *bench_world);
  });
}

}  // namespace tofpilot::sim::cli
