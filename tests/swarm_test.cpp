// SPDX-License-Identifier: Apache-2.0
// Swarms over DDS: `tofpilot sim serve` (lockstep) and `tofpilot avoid --lockstep` as two
// processes fly 10 drones in the maze and 50 in the hall for a bounded minute; the swarm guard
// keeps them apart: no drone-drone collision. Reports the DDS traffic (bytes on the namespace's
// loopback, which only this test uses) and the CPU each process spent per drone.
// Runs inside tools/netns-run (loopback only).
#include <signal.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/cli_runner.hpp"
#include "testing/process.hpp"

namespace tofpilot {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;

const std::filesystem::path kTofpilot = TOFPILOT_EXE;

/// Bytes sent on this network namespace's loopback (/proc/net/dev is per namespace).
std::uint64_t loopback_bytes() {
  std::ifstream in("/proc/net/dev");
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos || line.substr(0, colon).find("lo") == std::string::npos ||
        line.substr(0, colon).find_first_not_of(" lo") != std::string::npos) {
      continue;
    }
    std::istringstream fields(line.substr(colon + 1));
    std::uint64_t v[9] = {};
    for (auto& x : v) fields >> x;
    return v[8];  // receive: bytes packets errs drop fifo frame compressed multicast; then tx
  }
  return 0;
}

/// The per-drone objects of `sim serve --json` (one per line).
std::vector<nlohmann::json> summaries_of(const std::string& json_lines) {
  std::vector<nlohmann::json> out;
  std::istringstream in(json_lines);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

struct SwarmCase {
  const char* world;
  int drones;
  const char* cruise_height;
};

class SwarmOverDds : public ::testing::TestWithParam<SwarmCase> {};

TEST_P(SwarmOverDds, DronesSeeAndAvoidEachOtherWithNoDroneDroneCollision) {
  const SwarmCase c = GetParam();
  testing::ScratchDir scratch("swarm_test");
  constexpr double kFlightS = 60.0;
  const std::uint64_t bytes_before = loopback_bytes();
  ChildProcess avoid(kTofpilot,
                     {"avoid", "--lockstep", "--vmax", "1.0", "--cruise-height", c.cruise_height,
                      "--flight-time", std::to_string(kFlightS)},
                     scratch.path() / "avoid.log");
  ChildProcess sim(
      kTofpilot,
      {"sim", "serve", "--world", c.world, "--drones", std::to_string(c.drones), "--positioning",
       "absolute", "--duration", std::to_string(kFlightS), "--wait-peer", "30", "--json"},
      scratch.path() / "sim.log", scratch.path() / "sim.json");
  ASSERT_TRUE(sim.wait_for_exit(280s)) << "the flight did not end";
  avoid.signal(SIGINT);
  ASSERT_TRUE(avoid.wait_for_exit(10s));
  const std::uint64_t bytes = loopback_bytes() - bytes_before;
  const std::string log = sim.log();
  ASSERT_EQ(sim.exit_code(), 0) << log;
  EXPECT_EQ(avoid.exit_code(), 0) << avoid.log();
  const std::vector<nlohmann::json> drones =
      summaries_of(testing::slurp(scratch.path() / "sim.json"));
  ASSERT_EQ(drones.size(), static_cast<std::size_t>(c.drones)) << log;
  int crashed = 0;
  for (const nlohmann::json& d : drones) {
    EXPECT_NE(d.at("crash_kind"), "drone") << d.dump();
    crashed += d.at("crashed").get<bool>() ? 1 : 0;
  }
  const double sim_s = drones.front().at("sim_time_s").get<double>();
  const double drone_s = sim_s * c.drones;
  std::printf(
      "swarm %s, %d drones, %.0f s simulated: 0 drone-drone collisions, %d obstacle crashes; DDS "
      "%.1f MB on loopback = %.1f kB per simulated drone-second; CPU sim %.2f s + avoid %.2f s = "
      "%.2f ms per simulated drone-second (sim %.2f, avoid %.2f)\n",
      c.world, c.drones, sim_s, crashed, static_cast<double>(bytes) / 1e6,
      static_cast<double>(bytes) / 1e3 / drone_s, sim.cpu_seconds(), avoid.cpu_seconds(),
      1e3 * (sim.cpu_seconds() + avoid.cpu_seconds()) / drone_s, 1e3 * sim.cpu_seconds() / drone_s,
      1e3 * avoid.cpu_seconds() / drone_s);
  RecordProperty("obstacle_crashes", crashed);
  RecordProperty("dds_kB_per_drone_second",
                 std::to_string(static_cast<double>(bytes) / 1e3 / drone_s));
  RecordProperty("cpu_ms_per_drone_second_avoid",
                 std::to_string(1e3 * avoid.cpu_seconds() / drone_s));
  RecordProperty("cpu_ms_per_drone_second_sim", std::to_string(1e3 * sim.cpu_seconds() / drone_s));
}

INSTANTIATE_TEST_SUITE_P(Worlds, SwarmOverDds,
                         ::testing::Values(SwarmCase{"maze", 10, "0.5"},
                                           SwarmCase{"hall", 50, "0.6"}),
                         [](const ::testing::TestParamInfo<SwarmCase>& p) {
                           return std::string(p.param.world) + "_" + std::to_string(p.param.drones);
                         });

// Full flights (each world's own duration), seeds 1-3, in-process (`sim run`, the same
// AvoidService as `tofpilot avoid`), with positions in one shared frame: no drone may hit
// another. Asserted from the `--json` crash kind. (Over DDS: the demo's default swarm below,
// and the bounded minute above.)
struct FullFlightCase {
  const char* world;
  int drones;
};

class SwarmFullFlights : public ::testing::TestWithParam<FullFlightCase> {};

TEST_P(SwarmFullFlights, NoDroneDroneCollisionOverWholeFlightsAndSeeds) {
  const FullFlightCase c = GetParam();
  testing::ScratchDir scratch("swarm_full");
  int drones_total = 0, obstacle_crashes = 0;
  for (const int seed : {1, 2, 3}) {
    const auto json = scratch.path() / ("seed" + std::to_string(seed) + ".json");
    ChildProcess run(kTofpilot,
                     {"sim", "run", "--world", c.world, "--drones", std::to_string(c.drones),
                      "--positioning", "absolute", "--seed", std::to_string(seed), "--json"},
                     scratch.path() / "run.log", json);
    ASSERT_TRUE(run.wait_for_exit(120s));
    ASSERT_EQ(run.exit_code(), 0) << run.log();
    const auto drones = summaries_of(testing::slurp(json));
    ASSERT_EQ(drones.size(), static_cast<std::size_t>(c.drones));
    for (const nlohmann::json& d : drones) {
      EXPECT_NE(d.at("crash_kind"), "drone") << c.world << " seed " << seed << ": " << d.dump();
      EXPECT_FALSE(d.at("airborne_at_end").get<bool>()) << "not a whole flight: " << d.dump();
      obstacle_crashes += d.at("crash_kind") == "obstacle" ? 1 : 0;
      ++drones_total;
    }
  }
  std::printf(
      "swarm %s, %d drones x seeds 1-3, whole flights: 0 drone-drone collisions of %d "
      "drones, %d obstacle crashes\n",
      c.world, c.drones, drones_total, obstacle_crashes);
}

INSTANTIATE_TEST_SUITE_P(Worlds, SwarmFullFlights,
                         ::testing::Values(FullFlightCase{"maze", 10}, FullFlightCase{"office", 5},
                                           FullFlightCase{"hall", 20}),
                         [](const ::testing::TestParamInfo<FullFlightCase>& p) {
                           return std::string(p.param.world) + "_" + std::to_string(p.param.drones);
                         });

// Regression (issue 14): the README's demo (maze, 3 drones, seed 7) ended with drones 1 and 3
// colliding at 18.1 s: the maze flies the flow deck, whose positions the swarm guard cannot
// compare. The demo now flies a swarm only with a shared frame, and refuses flow for a swarm.
TEST(DemoSwarm, TheReadmeDemoFliesItsWholeFlightWithoutADroneDroneCollision) {
  testing::ScratchDir scratch("demo_swarm");
  for (const int seed : {7, 8}) {
    const auto json = scratch.path() / ("demo" + std::to_string(seed) + ".json");
    ChildProcess demo(kTofpilot,
                      {"demo", "--seed", std::to_string(seed), "--no-monitor", "--json", "--domain",
                       std::to_string(40 + seed), "--out", (scratch.path() / "out").string()},
                      scratch.path() / "demo.log", json);
    ASSERT_TRUE(demo.wait_for_exit(200s));
    ASSERT_EQ(demo.exit_code(), 0) << demo.log();
    const auto drones = summaries_of(testing::slurp(json));
    ASSERT_EQ(drones.size(), 3u) << demo.log();
    for (const nlohmann::json& d : drones) {
      EXPECT_NE(d.at("crash_kind"), "drone") << "seed " << seed << ": " << d.dump();
      EXPECT_FALSE(d.at("airborne_at_end").get<bool>()) << d.dump();
    }
  }
  ChildProcess flow(kTofpilot, {"demo", "--positioning", "flow", "--drones", "3"},
                    scratch.path() / "flow.log");
  ASSERT_TRUE(flow.wait_for_exit(20s));
  EXPECT_EQ(flow.exit_code(), 2) << "a flow-deck swarm must be refused: " << flow.log();
}

}  // namespace
}  // namespace tofpilot
