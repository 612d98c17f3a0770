// SPDX-License-Identifier: Apache-2.0
// A flight over DDS in lockstep (the simulator's DDS side + `tofpilot avoid --lockstep` as two
// participants) against the same flight in-process: the trajectories must agree, on Fast DDS
// and with the avoidance participant on Cyclone DDS. Runs inside tools/netns-run.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "tofpilot/avoid/avoid_participant.hpp"
#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/transport/dds_lockstep.hpp"
#include "tofpilot/world/world.hpp"

namespace tofpilot {
namespace {

using namespace std::chrono_literals;

struct Flight {
  std::vector<sim::FlightSummary> summaries;
  std::vector<sim::PlotTrack> tracks;
};

sim::RunOptions options_for(const sim::World&) {
  sim::RunOptions o;
  o.seed = 11;
  o.duration_s = 12.0;
  o.landing_margin_s = 6.0;
  return o;
}

Flight in_process(const sim::World& world) {
  const sim::RunResult r = sim::run_paper_flight(world, options_for(world));
  return {r.summaries, r.tracks};
}

Flight over_dds(const sim::World& world, dds::Vendor sim_vendor, dds::Vendor avoid_vendor,
                sim::DdsLockstepController::Counters* counters) {
  const sim::RunOptions o = options_for(world);
  avoid::AvoidParticipantOptions ao;
  ao.dds.vendor = avoid_vendor;
  ao.dds.name = "avoid";
  ao.service.params.max_vx_mps = static_cast<float>(o.vmax_mps.value_or(world.run.vmax_mps));
  ao.service.params.default_height_m = static_cast<float>(world.run.cruise_height_m);
  ao.service.steering = world.run.steering;
  ao.service.flight_time_s = *o.duration_s;
  ao.service.ack_every_frame = true;
  avoid::AvoidParticipant avoid(ao, nullptr);
  std::atomic<bool> stop{false};
  std::thread spinner([&] { avoid.run(stop); });

  sim::DdsLockstepOptions so;
  so.dds.vendor = sim_vendor;
  so.dds.name = "sim";
  so.takeoff_height_m = static_cast<float>(world.run.cruise_height_m);
  Flight f;
  {
    sim::DdsLockstepController link(so);
    EXPECT_TRUE(link.wait_for_peer(10s));
    sim::Simulation simulation(world, sim::make_sim_config(world, o), &link);
    simulation.run();
    f.summaries = simulation.summaries();
    f.tracks = simulation.tracks();
    *counters = link.counters();
  }
  stop = true;
  spinner.join();
  return f;
}

struct Pair {
  dds::Vendor sim;
  dds::Vendor avoid;
};

class SimOverDds : public ::testing::TestWithParam<Pair> {};

TEST_P(SimOverDds, LockstepFlightMatchesTheInProcessFlight) {
  const sim::World world = sim::load_world("wall");
  const Flight local = in_process(world);
  sim::DdsLockstepController::Counters counters;
  const Flight remote = over_dds(world, GetParam().sim, GetParam().avoid, &counters);
  ASSERT_EQ(remote.summaries.size(), 1u);
  const sim::FlightSummary& a = local.summaries[0];
  const sim::FlightSummary& b = remote.summaries[0];
  EXPECT_EQ(counters.frames_unanswered, 0u);
  EXPECT_GT(counters.frames_sent, 100u);
  EXPECT_EQ(a.crashed, b.crashed);
  EXPECT_EQ(a.landing_reason, b.landing_reason);
  EXPECT_NEAR(a.flight_time_s, b.flight_time_s, 1e-9);
  EXPECT_NEAR(a.distance_m, b.distance_m, 1e-3);
  ASSERT_TRUE(a.stop_distance_m && b.stop_distance_m);
  EXPECT_NEAR(*a.stop_distance_m, *b.stop_distance_m, 1e-3);
  // Point by point: the same trajectory.
  const auto& pa = local.tracks[0].points;
  const auto& pb = remote.tracks[0].points;
  ASSERT_EQ(pa.size(), pb.size());
  double worst_m = 0.0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    worst_m = std::max(worst_m, std::hypot(pa[i].position.x - pb[i].position.x,
                                           pa[i].position.y - pb[i].position.y));
  }
  RecordProperty("max_position_difference_m", std::to_string(worst_m));
  std::printf(
      "max position difference in-process vs DDS: %.9f m over %zu points; frames sent "
      "%llu, resent %llu\n",
      worst_m, pa.size(), static_cast<unsigned long long>(counters.frames_sent),
      static_cast<unsigned long long>(counters.frames_resent));
  EXPECT_LE(worst_m, 1e-3);
}

std::string pair_name(const ::testing::TestParamInfo<Pair>& p) {
  return std::string("sim_") + std::string(dds::to_string(p.param.sim)) + "_avoid_" +
         std::string(dds::to_string(p.param.avoid));
}

INSTANTIATE_TEST_SUITE_P(Vendors, SimOverDds,
                         ::testing::Values(Pair{dds::Vendor::kFastDds, dds::Vendor::kFastDds},
                                           Pair{dds::Vendor::kFastDds, dds::Vendor::kCyclone}),
                         pair_name);

}  // namespace
}  // namespace tofpilot
