// SPDX-License-Identifier: Apache-2.0
// The paper's flight experiments, flown by the paper policy in the simulator with fixed seeds.
// Each assertion is a band stated in docs/simulator.md ("Validation against the paper"), with
// the paper's figure beside it. Every test prints the measured table it judged.
#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {
namespace {

int worker_count() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

FlightSummary fly(const World& world, double vmax, std::uint64_t seed, int spawn_offset = 0) {
  RunOptions options;
  options.vmax_mps = vmax;
  options.seed = seed;
  options.spawn_offset = spawn_offset;
  return run_paper_flight(world, options).summaries.at(0);
}

bool reached(const FlightSummary& s, const std::string& region) {
  return std::find(s.regions_reached.begin(), s.regions_reached.end(), region) !=
         s.regions_reached.end();
}

// Paper: braking toward a 1.2 m x 1.3 m board with steering off, vmax 1-2.5 m/s, "stops about
// 0.2 m - 0.5 m away from the obstacle" in each case.
TEST(PaperValidation, BrakingInFrontOfAWallStops02To05MetresBefore) {
  const World world = load_world("wall");
  std::printf("vmax  seed  peak_mps  stop_m\n");
  for (const double vmax : {1.0, 1.5, 2.0, 2.5}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const FlightSummary s = fly(world, vmax, seed);
      std::printf("%4.1f  %4llu  %8.2f  %6.2f\n", vmax, static_cast<unsigned long long>(seed),
                  s.max_speed_mps, s.stop_distance_m.value_or(-1.0));
      EXPECT_FALSE(s.crashed) << "vmax " << vmax << " seed " << seed << ": " << s.crash_cause;
      ASSERT_TRUE(s.stop_distance_m.has_value()) << "vmax " << vmax << " never stopped";
      EXPECT_GE(*s.stop_distance_m, 0.2) << "vmax " << vmax << " seed " << seed;
      EXPECT_LE(*s.stop_distance_m, 0.5) << "vmax " << vmax << " seed " << seed;
      // Like the paper's peaks (1.11-1.92 m/s), the run-up limits the speed reached.
      EXPECT_GT(s.max_speed_mps, 0.9);
      EXPECT_LT(s.max_speed_mps, 1.15 * vmax);
    }
  }
}

// Paper: a person jumps in front of the drone leaving about 1.5 m; avoided at 1, 1.5 and 2 m/s
// (peaks 1.36, 1.65, 1.93), hit at 2.5 m/s (peak 2.66; "several trials ... very similar").
TEST(PaperValidation, PersonSteppingInIsAvoidedUpTo2AndHitAt25) {
  const World world = load_world("person");
  constexpr int kTrials = 20;
  std::map<double, int> hits;
  for (const double vmax : {1.0, 1.5, 2.0, 2.5}) {
    for (int k = 1; k <= kTrials; ++k) {
      const FlightSummary s = fly(world, vmax, static_cast<std::uint64_t>(k));
      if (s.crashed) {
        EXPECT_EQ(s.crash_kind, CrashKind::kPerson) << s.crash_cause;
        ++hits[vmax];
      }
    }
    std::printf("vmax %.1f m/s: person hit in %d of %d trials\n", vmax, hits[vmax], kTrials);
  }
  EXPECT_EQ(hits[1.0], 0);
  EXPECT_EQ(hits[1.5], 0);
  EXPECT_LE(hits[2.0], 2);  // at most 10 %
  EXPECT_GE(hits[2.5], 8);  // at least 40 %
}

// Paper: 4 m pipes, 3 trials each: 75 cm always passed, 65 cm once, 55 cm never even entered.
TEST(PaperValidation, NarrowPipes75Passed65Sometimes55NotEntered) {
  constexpr int kTrials = 20;
  std::map<int, int> passed, entered;
  for (const int width_cm : {55, 65, 75}) {
    const World world = load_world("pipe-" + std::to_string(width_cm));
    for (int k = 0; k < kTrials; ++k) {
      const FlightSummary s = fly(world, world.run.vmax_mps, static_cast<std::uint64_t>(k + 1));
      passed[width_cm] += reached(s, "exit") ? 1 : 0;
      entered[width_cm] += reached(s, "inside") ? 1 : 0;
    }
    std::printf("pipe %d cm: entered %d, passed %d of %d\n", width_cm, entered[width_cm],
                passed[width_cm], kTrials);
  }
  EXPECT_GE(passed[75], 18);  // >= 90 %
  EXPECT_GE(passed[65], 4);   // sometimes: 20-90 %
  EXPECT_LE(passed[65], 18);
  EXPECT_EQ(passed[55], 0);
  EXPECT_LE(entered[55], 3);  // "did not even enter": at most 15 % get in
}

// Paper: three maze flights at vmax 1 m/s, 0.5 m height, no crash, 6'31"-6'45" until the
// low-battery landing, 206 m on average, 0.52 m/s mean speed.
TEST(PaperValidation, MazeFlownForMoreThanSixMinutesAtAboutHalfAMetrePerSecond) {
  const World world = load_world("maze");
  for (int k = 0; k < 3; ++k) {
    const FlightSummary s = fly(world, 1.0, static_cast<std::uint64_t>(k + 1), k);
    std::printf(
        "maze flight %d: %.0f s, %.1f m, %.2f m/s, %s\n", k + 1, s.flight_time_s, s.distance_m,
        s.mean_speed_mps,
        s.crashed ? s.crash_cause.c_str() : std::string(to_string(s.landing_reason)).c_str());
    EXPECT_FALSE(s.crashed) << s.crash_cause;
    EXPECT_EQ(s.landing_reason, LandingReason::kBatteryLow);
    EXPECT_GT(s.flight_time_s, 360.0);
    EXPECT_LT(s.flight_time_s, 450.0);
    EXPECT_GE(s.mean_speed_mps, 0.42);
    EXPECT_LE(s.mean_speed_mps, 0.62);
  }
}

// Paper: 20 flights per speed in an 11 m x 6 m meeting room at 0.4 m: 100/80/40/10 %
// crash-free at 0.5/1/1.5/2 m/s; "almost all crashes are due to highly reflective obstacles".
TEST(PaperValidation, OfficeCrashFreeRateFallsWithSpeedAndCrashesAreMostlyReflective) {
  const World world = load_world("office");
  SweepOptions options;
  options.vmax_mps = {0.5, 1.0, 1.5, 2.0};
  options.flights = 20;
  options.jobs = worker_count();
  const std::vector<SweepRow> rows = run_sweep(world, options);
  ASSERT_EQ(rows.size(), 4u);
  int crashes = 0, reflective = 0;
  for (const SweepRow& r : rows) {
    std::printf("office vmax %.1f: crash-free %2d/%d, mean flight %.0f s, %.0f m; causes:",
                r.vmax_mps, r.crash_free, r.flights, r.mean_flight_time_s, r.mean_distance_m);
    for (const auto& c : r.crash_causes) {
      std::printf(" %s", c.c_str());
      ++crashes;
      reflective += (c == "metal" || c == "glass") ? 1 : 0;
    }
    std::printf("\n");
  }
  // The calibration target is the paper's figure within 15 points at 100 flights per speed
  // (docs/simulator.md); 20 flights spread by about 10 more.
  constexpr std::array<double, 4> kPaper{1.0, 0.8, 0.4, 0.1};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR(rows[i].crash_free_rate, kPaper[i], 0.25) << "vmax " << rows[i].vmax_mps;
    if (i > 0) {
      EXPECT_LE(rows[i].crash_free_rate, rows[i - 1].crash_free_rate + 0.1)
          << "vmax " << rows[i].vmax_mps;
    }
  }
  ASSERT_GT(crashes, 0);
  EXPECT_GE(2 * reflective, crashes) << reflective << " of " << crashes << " on metal or glass";
}

}  // namespace
}  // namespace tofpilot::sim
