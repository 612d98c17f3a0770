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

}  // namespace
}  // namespace tofpilot
