// SPDX-License-Identifier: Apache-2.0
// The lockstep engine flown by scripted test controllers: message schedules, command
// application, crashes, the watchdog, people, metrics, determinism and configuration errors;
// and PaperController fed crafted uplinks.
#include "tofpilot/sim/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/controller.hpp"
#include "tofpilot/sim/paper_controller.hpp"
#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {
namespace {

using idl::CommandMode;
using idl::FlightMode;

constexpr double kTickHz = 300.0;
constexpr float kCruiseM = 0.6f;
constexpr double kBodyRadiusM = 0.065;   // DroneParams default
constexpr double kMountForwardM = 0.03;  // TofConfig default

// --- worlds built in code ---------------------------------------------------------------------

Obstacle box(const std::string& name, Vec2 min, Vec2 max, Material material, double z_max_m = 1.3) {
  Obstacle o;
  o.name = name;
  o.kind = Obstacle::Kind::kPolygon;
  o.polygon = {{min.x, min.y}, {max.x, min.y}, {max.x, max.y}, {min.x, max.y}};
  o.z_min_m = 0.0;
  o.z_max_m = z_max_m;
  o.material = material;
  return o;
}

World open_world(std::vector<Spawn> spawns) {
  World w;
  w.name = "test";
  w.spawns = std::move(spawns);
  return w;
}

/// One spawn at the origin facing +x, and a 1.2 m wide board whose near face is at x = `x`.
World wall_world(double x, Material material = Material::kBrown) {
  World w = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  w.obstacles.push_back(box("board", {x, -0.6}, {x + 0.05, 0.6}, material));
  return w;
}

/// A configuration without the random parts of the drone model, for exact expectations.
SimConfig quiet_config(double max_time_s = 30.0) {
  SimConfig c;
  c.max_time_s = max_time_s;
  c.drone.drift_sigma_mps = 0.0;
  c.drone.velocity_noise_mps = 0.0;
  return c;
}

idl::Command command(std::uint16_t id, CommandMode mode, float vx = 0.0f, float yaw_dps = 0.0f,
                     float z_m = kCruiseM) {
  idl::Command c{};
  c.drone_id = id;
  c.mode = mode;
  c.source_id = 1;
  c.vx_mps = vx;
  c.yaw_rate_dps = yaw_dps;
  c.z_m = z_m;
  return c;
}

// --- test controllers ---------------------------------------------------------------------

/// Everything one exchange() call delivered for one drone, copied.
struct Received {
  std::uint64_t now_ns = 0;
  std::uint16_t drone_id = 0;
  std::optional<idl::DepthFrame> depth;
  std::optional<idl::DroneState> state;
};

/// Records every uplink and lets a script answer each one.
class ScriptedController final : public Controller {
 public:
  using Script =
      std::function<void(double t_s, const DroneUplink& up, std::vector<idl::Command>* out)>;
  explicit ScriptedController(Script script = {}) : script_(std::move(script)) {}

  void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                std::vector<idl::Command>* commands) override {
    ++calls;
    last_now_ns = now_ns;
    for (const DroneUplink& up : uplinks) {
      Received r;
      r.now_ns = now_ns;
      r.drone_id = up.drone_id;
      if (up.depth) r.depth = *up.depth;
      if (up.state) r.state = *up.state;
      log.push_back(r);
      if (script_) script_(static_cast<double>(now_ns) * 1e-9, up, commands);
    }
  }

  std::vector<Received> log;
  int calls = 0;
  std::uint64_t last_now_ns = 0;

 private:
  Script script_;
};

/// Takes off on the first landed state, then (once flying) streams `vx` at every state until
/// `stop_s`; afterwards `after` (if given) decides.
ScriptedController::Script take_off_and_fly(float vx, double stop_s = 1e9,
                                            ScriptedController::Script after = {}) {
  auto took_off = std::make_shared<std::map<std::uint16_t, bool>>();
  return [=](double t, const DroneUplink& up, std::vector<idl::Command>* out) {
    if (!up.state) return;
    if (!(*took_off)[up.drone_id] && up.state->flight_mode == FlightMode::kLanded) {
      out->push_back(command(up.drone_id, CommandMode::kTakeOff));
      (*took_off)[up.drone_id] = true;
      return;
    }
    if (up.state->flight_mode != FlightMode::kFlying) return;
    if (t < stop_s) {
      out->push_back(command(up.drone_id, CommandMode::kVelocity, vx));
    } else if (after) {
      after(t, up, out);
    }
  };
}

std::uint64_t ticks_of(std::uint64_t ns) {
  return static_cast<std::uint64_t>(std::llround(static_cast<double>(ns) * kTickHz * 1e-9));
}

// --- scheduling ---------------------------------------------------------------------------

TEST(Engine, PublishesFramesAt15HzAndStatesAt100HzWithIdsAndSequences) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}, Spawn{{2.0, 0.0}, 90.0, 0}});
  SimConfig config = quiet_config(5.0);
  config.drones = 2;
  config.first_drone_id = 10;
  ScriptedController controller(take_off_and_fly(0.0f, 0.0));  // take off, then hover
  Simulation sim(world, config, &controller);
  sim.run();
  EXPECT_EQ(sim.tick(), 1500u);
  EXPECT_DOUBLE_EQ(sim.time_s(), 5.0);
  EXPECT_EQ(sim.drone_count(), 2);
  for (const std::uint16_t id : {std::uint16_t{10}, std::uint16_t{11}}) {
    std::vector<const Received*> frames, states;
    for (const Received& r : controller.log) {
      if (r.drone_id != id) continue;
      EXPECT_TRUE(r.depth || r.state) << "empty uplink";
      if (r.depth) frames.push_back(&r);
      if (r.state) states.push_back(&r);
    }
    // States: every third tick from tick 0, stamped with the tick time.
    ASSERT_EQ(states.size(), 500u) << "drone " << id;
    for (std::size_t i = 0; i < states.size(); ++i) {
      const idl::DroneState& s = *states[i]->state;
      EXPECT_EQ(s.drone_id, id);
      EXPECT_EQ(s.seq, i + 1);
      EXPECT_EQ(s.stamp_ns, states[i]->now_ns);
      EXPECT_EQ(ticks_of(s.stamp_ns), 3 * i);
    }
    // Frames: only while flying (from the take-off), one per 20 ticks.
    EXPECT_GE(frames.size(), 73u) << "drone " << id;
    EXPECT_LE(frames.size(), 75u) << "drone " << id;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const idl::DepthFrame& f = *frames[i]->depth;
      EXPECT_EQ(f.drone_id, id);
      EXPECT_EQ(f.seq, i + 1);
      EXPECT_EQ(f.sensor, idl::Sensor::kFront);
      EXPECT_EQ(f.resolution, 8);
      EXPECT_EQ(f.drone_stamp_ns, frames[i]->now_ns);
      if (i > 0) {
        EXPECT_EQ(ticks_of(f.drone_stamp_ns) - ticks_of(frames[i - 1]->depth->drone_stamp_ns), 20u);
      }
    }
  }
  const auto summaries = sim.summaries();
  ASSERT_EQ(summaries.size(), 2u);
  EXPECT_EQ(summaries[0].drone_id, 10);
  EXPECT_EQ(summaries[1].drone_id, 11);
  std::size_t frames_10 = 0;
  for (const Received& r : controller.log) {
    if (r.drone_id == 10 && r.depth) ++frames_10;
  }
  EXPECT_EQ(summaries[0].depth_frames, frames_10);
  EXPECT_TRUE(summaries[0].airborne_at_end);
  EXPECT_EQ(summaries[0].commands, 1u);  // the take-off
}

TEST(Engine, DeliversEachFrameTheSensorLatencyAfterItsGeometry) {
  // A big board 3 m ahead, an ideal sensor (exact perpendicular distance), 1 m/s straight on.
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  world.obstacles.push_back(box("board", {3.0, -3.0}, {3.1, 3.0}, Material::kWhite, 2.0));
  SimConfig config = quiet_config(4.5);
  config.tof.realistic = false;
  ScriptedController controller(take_off_and_fly(1.0f));
  Simulation sim(world, config, &controller);
  std::vector<double> x_before;  // x at the start of tick k (what tick k's sensor sees)
  while (!sim.finished()) {
    x_before.push_back(sim.drone(0).truth().position.x);
    sim.step();
  }
  const auto latency_ticks = static_cast<std::size_t>(std::llround(config.tof.latency_s * kTickHz));
  ASSERT_EQ(latency_ticks, 15u);
  int checked = 0;
  for (const Received& r : controller.log) {
    if (!r.depth) continue;
    const std::size_t k = ticks_of(r.now_ns);
    if (k < latency_ticks || x_before[k - latency_ticks] < 0.5) continue;  // at cruise speed
    ASSERT_LT(x_before[k], 2.5);
    // Centre zones (rows 3-4, cols 3-4) look straight at the board.
    const double d = r.depth->distance_mm[3 * 8 + 3] * 1e-3;
    ASSERT_EQ(r.depth->status[3 * 8 + 3], 5);
    const double delayed = 3.0 - (x_before[k - latency_ticks] + kMountForwardM);
    const double current = 3.0 - (x_before[k] + kMountForwardM);
    EXPECT_NEAR(d, delayed, 0.002) << "frame at tick " << k;
    EXPECT_GT(d - current, 0.04) << "frame at tick " << k;  // 50 ms at ~1 m/s
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(Engine, AppliesCommandsInTheSameTickInOrder) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  std::vector<std::vector<idl::Command>> script = {
      {command(1, CommandMode::kTakeOff)},
      {command(1, CommandMode::kTakeOff), command(1, CommandMode::kLand)},
      {command(1, CommandMode::kLand), command(1, CommandMode::kTakeOff)},
  };
  // Take-off then land: landing from the floor cuts the motors at once (below the cut-off).
  const DronePhase expected[] = {DronePhase::kTakingOff, DronePhase::kFalling,
                                 DronePhase::kTakingOff};
  const std::uint64_t expected_commands[] = {1, 2, 2};
  for (std::size_t i = 0; i < script.size(); ++i) {
    ScriptedController controller([&, i](double, const DroneUplink&, std::vector<idl::Command>* o) {
      for (const auto& c : script[i]) o->push_back(c);
      script[i].clear();  // once
    });
    Simulation sim(world, quiet_config(), &controller);
    ASSERT_TRUE(sim.step());
    EXPECT_EQ(controller.calls, 1);
    EXPECT_EQ(sim.drone(0).phase(), expected[i]) << "script " << i;
    EXPECT_EQ(sim.summaries()[0].commands, expected_commands[i]);
  }
  // A velocity setpoint takes effect in the tick it is returned.
  bool sent = false;
  ScriptedController controller(
      [&](double t, const DroneUplink& up, std::vector<idl::Command>* out) {
        if (!up.state) return;
        if (t == 0.0) out->push_back(command(1, CommandMode::kTakeOff));
        if (!sent && up.state->flight_mode == FlightMode::kFlying) {
          out->push_back(command(1, CommandMode::kVelocity, 0.5f));
          sent = true;
        }
      });
  Simulation sim(world, quiet_config(), &controller);
  while (!sent && sim.step()) {
  }
  ASSERT_TRUE(sent);
  EXPECT_EQ(sim.drone(0).phase(), DronePhase::kFlying);
  EXPECT_GT(sim.drone(0).truth().accel_mps2.x, 0.0);
}

TEST(Engine, IgnoresCommandsForUnknownDrones) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  ScriptedController controller([](double, const DroneUplink&, std::vector<idl::Command>* out) {
    out->push_back(command(99, CommandMode::kTakeOff));
    out->push_back(command(0, CommandMode::kTakeOff));
    out->push_back(command(2, CommandMode::kTakeOff));
  });
  Simulation sim(world, quiet_config(2.0), &controller);
  sim.run();
  EXPECT_EQ(sim.drone(0).phase(), DronePhase::kLanded);
  const FlightSummary s = sim.summaries().front();
  EXPECT_EQ(s.commands, 0u);
  EXPECT_EQ(s.flight_time_s, 0.0);
  EXPECT_GT(controller.calls, 100);
}

// --- crashes, end of run, watchdog ------------------------------------------------------------

TEST(Engine, ScriptedFlightIntoAWallCrashesAndEndsTheRun) {
  for (const Material material : {Material::kBrown, Material::kMetal}) {
    const World world = wall_world(3.0, material);
    ScriptedController controller(take_off_and_fly(1.0f));
    Simulation sim(world, quiet_config(30.0), &controller);
    sim.run();
    const FlightSummary s = sim.summaries().front();
    const std::string m(to_string(material));
    EXPECT_TRUE(s.crashed);
    EXPECT_EQ(s.crash_kind, CrashKind::kObstacle);
    EXPECT_EQ(s.crash_cause, "obstacle 'board' (" + m + ")");  // the JSON's crash_cause
    EXPECT_EQ(s.crash_material, material);
    EXPECT_EQ(s.crash_with, "board");
    EXPECT_EQ(crash_label(s), m);
    EXPECT_EQ(s.landing_reason, LandingReason::kNone);
    EXPECT_FALSE(s.airborne_at_end);
    EXPECT_NEAR(s.crash_position.x, 3.0 - kBodyRadiusM, 0.01);
    EXPECT_NEAR(s.crash_position.y, 0.0, 1e-6);
    EXPECT_LE(s.min_clearance_m, 0.0);
    EXPECT_EQ(sim.drone(0).phase(), DronePhase::kCrashed);
    // The run ends at the crash (once a state has said so), long before max_time_s.
    EXPECT_TRUE(sim.finished());
    EXPECT_NEAR(sim.time_s(), s.crash_time_s, 0.01 + 2.0 / kTickHz);
    EXPECT_GT(s.crash_time_s, 4.0);  // ~2.2 s take-off + 2.9 m at 1 m/s
    EXPECT_LT(s.crash_time_s, 6.5);
    EXPECT_FALSE(sim.step());
    ASSERT_EQ(sim.tracks().size(), 1u);
    ASSERT_TRUE(sim.tracks()[0].crash_position.has_value());
    EXPECT_EQ(sim.tracks()[0].crash_cause, s.crash_cause);
  }
}

TEST(Engine, DroneWithoutCommandsNeverTakesOffAndTheRunStopsAtMaxTime) {
  const World world = wall_world(3.0);
  ScriptedController controller;  // listens, never answers
  SimConfig config = quiet_config(2.5);
  Simulation sim(world, config, &controller);
  sim.run();
  EXPECT_TRUE(sim.finished());
  EXPECT_EQ(sim.tick(), 750u);
  EXPECT_DOUBLE_EQ(sim.time_s(), 2.5);
  EXPECT_EQ(sim.time_ns(), 2'500'000'000u);
  const FlightSummary s = sim.summaries().front();
  EXPECT_FALSE(s.crashed);
  EXPECT_FALSE(s.airborne_at_end);
  EXPECT_EQ(s.flight_time_s, 0.0);
  EXPECT_EQ(s.distance_m, 0.0);
  EXPECT_EQ(s.depth_frames, 0u);  // the sensor runs only in flight
  EXPECT_EQ(s.landing_reason, LandingReason::kNone);
  EXPECT_EQ(sim.drone(0).phase(), DronePhase::kLanded);
  // No controller at all works too.
  Simulation alone(world, config, nullptr);
  alone.run();
  EXPECT_EQ(alone.tick(), 750u);
}

TEST(Engine, StillFlyingAtMaxTimeIsReported) {
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  ScriptedController controller(take_off_and_fly(0.5f));
  Simulation sim(world, quiet_config(6.0), &controller);
  sim.run();
  const FlightSummary s = sim.summaries().front();
  EXPECT_TRUE(s.airborne_at_end);
  EXPECT_FALSE(s.crashed);
  EXPECT_NEAR(s.flight_time_s, 6.0, 1e-9);  // from the take-off at tick 0
  EXPECT_EQ(sim.tick(), 1800u);
}

TEST(Engine, WatchdogDropsADroneWhoseControllerFallsSilentAndThatIsACrash) {
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  double last_setpoint_s = 0.0;
  ScriptedController controller(
      [&, fly = take_off_and_fly(0.5f, 4.0)](double t, const DroneUplink& up,
                                             std::vector<idl::Command>* out) {
        const std::size_t before = out->size();
        fly(t, up, out);
        if (out->size() > before && out->back().mode == CommandMode::kVelocity) last_setpoint_s = t;
      });
  Simulation sim(world, quiet_config(30.0), &controller);
  sim.run();
  // Motors off 2 s after the last setpoint, then ~0.35 s of free fall from 0.6 m: a fall is a
  // crash (it counts against reliability), not a landing.
  const FlightSummary s = sim.summaries().front();
  EXPECT_TRUE(s.crashed);
  EXPECT_EQ(s.crash_kind, CrashKind::kFall) << s.crash_cause;
  EXPECT_NE(s.crash_cause.find("watchdog"), std::string::npos) << s.crash_cause;
  EXPECT_EQ(s.landing_reason, LandingReason::kNone);
  EXPECT_EQ(sim.drone(0).landing_cause(), LandingCause::kWatchdog);
  EXPECT_EQ(sim.drone(0).phase(), DronePhase::kCrashed);
  EXPECT_NEAR(last_setpoint_s, 4.0, 0.02);
  EXPECT_NEAR(sim.time_s(), last_setpoint_s + 2.0 + 0.35, 0.05);
  EXPECT_TRUE(sim.finished());
  EXPECT_FALSE(sim.tracks()[0].land_position.has_value());
  ASSERT_TRUE(sim.tracks()[0].crash_position.has_value());
}

TEST(Engine, WatchdogOnTheGroundIsALandingNotAFall) {
  // A controller that takes off, flies, lands itself, then stays silent: the watchdog has
  // nothing to cut in the air, so the flight ends as a landing.
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  ScriptedController controller(take_off_and_fly(
      0.5f, 2.0, [](double, const DroneUplink& up, std::vector<idl::Command>* out) {
        out->push_back(command(up.drone_id, CommandMode::kLand));
      }));
  Simulation sim(world, quiet_config(30.0), &controller);
  sim.run();
  const FlightSummary s = sim.summaries().front();
  EXPECT_FALSE(s.crashed) << s.crash_cause;
  EXPECT_EQ(s.landing_reason, LandingReason::kLandCommand);
}

TEST(Engine, AServiceRunKeepsServingAfterEveryDroneLandedAndFliesTheSecondTakeOff) {
  // Regression: `sim serve --realtime` ended once every drone had landed once, even if one took
  // off again. A service run (end_when_all_down = false) goes on to max_time_s.
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  int takeoffs = 0;
  bool flew_again = false;
  ScriptedController controller([&](double t, const DroneUplink& up, auto* out) {
    if (!up.state) return;
    const FlightMode mode = up.state->flight_mode;
    if (mode == FlightMode::kLanded && (takeoffs == 0 || (takeoffs == 1 && t > 6.0))) {
      out->push_back(command(up.drone_id, CommandMode::kTakeOff));
      ++takeoffs;
    } else if (mode == FlightMode::kFlying || mode == FlightMode::kTakingOff) {
      if (takeoffs == 2) flew_again = true;
      if (t > 3.0 && takeoffs == 1) out->push_back(command(up.drone_id, CommandMode::kLand));
    }
  });
  SimConfig config = quiet_config(12.0);
  config.end_when_all_down = false;
  Simulation sim(world, config, &controller);
  sim.run();
  EXPECT_EQ(takeoffs, 2);
  EXPECT_TRUE(flew_again);
  EXPECT_NEAR(sim.time_s(), 12.0, 0.01) << "a service ends at max_time_s, not at the landing";
  EXPECT_TRUE(sim.summaries().front().airborne_at_end);

  // The same script as a flight ends at the first landing.
  takeoffs = 0;
  flew_again = false;
  Simulation flight(world, quiet_config(12.0), &controller);
  flight.run();
  EXPECT_EQ(takeoffs, 1);
  EXPECT_LT(flight.time_s(), 6.0);
}

TEST(Engine, LandingReasonsAreNamed) {
  struct Case {
    std::uint16_t source_id;
    double flight_time_s;   // SimConfig::flight_time_s
    double hover_to_low_s;  // battery capacity
    LandingReason expected;
  };
  const Case cases[] = {{1, 0.0, 437.0, LandingReason::kLandCommand},
                        {0, 0.0, 437.0, LandingReason::kGroundCommand},
                        {1, 3.0, 437.0, LandingReason::kFlightTimer},
                        {1, 3.0, 4.0, LandingReason::kBatteryLow}};
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  for (const Case& c : cases) {
    SimConfig config = quiet_config(30.0);
    config.flight_time_s = c.flight_time_s;
    config.drone.hover_to_low_voltage_s = c.hover_to_low_s;
    ScriptedController controller(
        take_off_and_fly(0.3f, 5.5, [&](double, const DroneUplink& up, auto* out) {
          idl::Command land = command(up.drone_id, CommandMode::kLand);
          land.source_id = c.source_id;
          out->push_back(land);
        }));
    Simulation sim(world, config, &controller);
    sim.run();
    const FlightSummary s = sim.summaries().front();
    EXPECT_EQ(s.landing_reason, c.expected);
    EXPECT_FALSE(s.crashed);
    EXPECT_FALSE(s.airborne_at_end);
    EXPECT_LT(sim.time_s(), 10.0);
  }
}

TEST(Engine, DronesFlownHeadOnCrashIntoEachOther) {
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}, Spawn{{3.0, 0.0}, 180.0, 0}});
  SimConfig config = quiet_config(30.0);
  config.drones = 2;
  ScriptedController controller(take_off_and_fly(1.0f));
  Simulation sim(world, config, &controller);
  sim.run();
  const auto s = sim.summaries();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(s[0].crashed);
  EXPECT_TRUE(s[1].crashed);
  EXPECT_EQ(s[0].crash_kind, CrashKind::kDrone);
  EXPECT_EQ(s[1].crash_kind, CrashKind::kDrone);
  EXPECT_EQ(s[0].crash_with, "2");
  EXPECT_EQ(s[1].crash_with, "1");
  EXPECT_EQ(s[0].crash_cause, "drone 2");
  EXPECT_EQ(s[1].crash_cause, "drone 1");
  EXPECT_DOUBLE_EQ(s[0].crash_time_s, s[1].crash_time_s);
  // They meet in the middle, bodies touching.
  EXPECT_NEAR(s[0].crash_position.x, 1.5 - kBodyRadiusM, 0.01);
  EXPECT_NEAR(s[1].crash_position.x, 1.5 + kBodyRadiusM, 0.01);
  EXPECT_TRUE(sim.finished());
}

TEST(Engine, WithoutDroneCollisionsTheyFlyThroughEachOther) {
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}, Spawn{{3.0, 0.0}, 180.0, 0}});
  SimConfig config = quiet_config(8.0);
  config.drones = 2;
  config.drone_collisions = false;  // the bench's setting
  ScriptedController controller(take_off_and_fly(1.0f));
  Simulation sim(world, config, &controller);
  sim.run();
  for (const FlightSummary& s : sim.summaries()) {
    EXPECT_FALSE(s.crashed) << s.crash_cause;
    EXPECT_LT(s.min_clearance_m, 0.0);  // they did overlap
  }
}

TEST(Engine, DronesAtDifferentHeightsPassEachOther) {
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}, Spawn{{3.0, 0.0}, 180.0, 0}});
  SimConfig config = quiet_config(8.0);
  config.drones = 2;
  ScriptedController controller([](double, const DroneUplink& up, std::vector<idl::Command>* out) {
    if (!up.state) return;
    const float z = up.drone_id == 1 ? 0.5f : 0.8f;
    if (up.state->flight_mode == FlightMode::kLanded) {
      out->push_back(command(up.drone_id, CommandMode::kTakeOff, 0.0f, 0.0f, z));
    } else if (up.state->flight_mode == FlightMode::kFlying) {
      out->push_back(command(up.drone_id, CommandMode::kVelocity, 1.0f, 0.0f, z));
    }
  });
  Simulation sim(world, config, &controller);
  sim.run();
  for (const auto& s : sim.summaries()) EXPECT_FALSE(s.crashed) << s.crash_cause;
  EXPECT_GT(sim.drone(0).truth().position.x, 3.0);  // past each other
  EXPECT_LT(sim.drone(1).truth().position.x, 0.0);
}

// --- people ----------------------------------------------------------------------------------

Person walker(std::vector<Vec2> waypoints) {
  Person p;
  p.name = "walker";
  p.speed_mps = 1.0;
  p.waypoints = std::move(waypoints);
  return p;
}

/// Steps `sim` until `t_s` and returns the person's position then.
Vec2 person_at(Simulation& sim, double t_s, std::size_t person = 0) {
  while (sim.time_s() < t_s - 0.5 / kTickHz && sim.step()) {
  }
  return sim.person_positions().at(person);
}

void expect_at(Vec2 actual, Vec2 expected, double tol, const char* what) {
  EXPECT_NEAR(actual.x, expected.x, tol) << what;
  EXPECT_NEAR(actual.y, expected.y, tol) << what;
}

TEST(Engine, PeopleWalkAlongTheirWaypointsAtTheirSpeed) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  world.people.push_back(walker({{0.0, 5.0}, {4.0, 5.0}, {4.0, 9.0}}));
  Person fast = walker({{10.0, 0.0}, {10.0, 3.0}});
  fast.name = "fast";
  fast.speed_mps = 1.5;
  world.people.push_back(fast);
  Simulation sim(world, quiet_config(20.0), nullptr);
  expect_at(sim.person_positions()[0], {0.0, 5.0}, 1e-12, "start");
  expect_at(person_at(sim, 2.0), {2.0, 5.0}, 1e-6, "t=2");
  expect_at(sim.person_positions()[1], {10.0, 3.0}, 1e-6, "fast at t=2");  // 3 m at 1.5 m/s
  expect_at(person_at(sim, 6.0), {4.0, 7.0}, 1e-6, "t=6, round the corner");
  expect_at(person_at(sim, 8.0), {4.0, 9.0}, 1e-6, "t=8, at the end");
  expect_at(person_at(sim, 12.0), {4.0, 9.0}, 1e-12, "no loop: stands still");
}

TEST(Engine, LoopingPeopleWalkBackAndGoRoundAgain) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  Person p = walker({{0.0, 5.0}, {2.0, 5.0}, {2.0, 6.0}});
  p.loop = true;  // round: 2 + 1 + sqrt(5) m
  world.people.push_back(p);
  Simulation sim(world, quiet_config(20.0), nullptr);
  const double round_m = 3.0 + std::sqrt(5.0);
  constexpr double kTickM = 1.0 / kTickHz;  // the times fall between ticks
  expect_at(person_at(sim, 3.0 + 0.5 * std::sqrt(5.0)), {1.0, 5.5}, kTickM, "walking back");
  expect_at(person_at(sim, round_m), {0.0, 5.0}, kTickM, "back at the start");
  expect_at(person_at(sim, round_m + 1.0), {1.0, 5.0}, kTickM, "second round");
}

TEST(Engine, StartDelayAndDwellPausePeople) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  Person late = walker({{0.0, 5.0}, {4.0, 5.0}});
  late.start_delay_s = 1.0;
  world.people.push_back(late);
  Person dweller = walker({{0.0, 8.0}, {2.0, 8.0}});
  dweller.name = "dweller";
  dweller.loop = true;
  dweller.dwell_s = 1.0;  // round of 4 s, then 1 s at waypoints[0]
  world.people.push_back(dweller);
  Simulation sim(world, quiet_config(20.0), nullptr);
  expect_at(person_at(sim, 0.9), {0.0, 5.0}, 1e-12, "delayed");
  expect_at(sim.person_positions()[1], {0.9, 8.0}, 1e-6, "no dwell before the first round");
  expect_at(person_at(sim, 1.5), {0.5, 5.0}, 1e-6, "walking after the delay");
  expect_at(person_at(sim, 4.5, 1), {0.0, 8.0}, 1e-6, "dwelling after the first round");
  expect_at(person_at(sim, 4.95, 1), {0.0, 8.0}, 1e-6, "still dwelling");
  expect_at(person_at(sim, 5.5, 1), {0.5, 8.0}, 0.01, "second round");
  expect_at(person_at(sim, 9.5, 1), {0.0, 8.0}, 1e-6, "dwelling after the second round");
}

TEST(Engine, WalkingPersonWaitsWhileAFlyingDroneIsInFront) {
  // Drone 1 hovers at the origin, right in the walker's path; drone 2 hovers far off (so the
  // run goes on after drone 1 lands).
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}, Spawn{{0.0, 20.0}, 0.0, 0}});
  Person p = walker({{4.0, 0.0}, {-4.0, 0.0}});
  p.radius_m = 0.2;
  p.yield_distance_m = 1.0;
  world.people.push_back(p);
  SimConfig config = quiet_config(14.0);
  config.drones = 2;
  ScriptedController controller([](double t, const DroneUplink& up, auto* out) {
    if (!up.state) return;
    if (up.state->flight_mode == FlightMode::kLanded && t < 1.0) {
      out->push_back(command(up.drone_id, CommandMode::kTakeOff));
    } else if (up.drone_id == 1 && t >= 8.0 && up.state->flight_mode == FlightMode::kFlying) {
      out->push_back(command(up.drone_id, CommandMode::kLand));
    }
  });
  Simulation sim(world, config, &controller);
  // Waits where the drone is within yield_distance_m + radius_m = 1.2 m in front.
  const Vec2 waiting = person_at(sim, 7.5);
  EXPECT_NEAR(waiting.x, 1.2, 0.01);
  EXPECT_NEAR(waiting.y, 0.0, 1e-9);
  EXPECT_FALSE(sim.summaries()[0].crashed);
  // Once drone 1 is down (about 2.4 s after the land command) the person walks on.
  const Vec2 later = person_at(sim, 13.0);
  EXPECT_LT(later.x, 0.0);
  EXPECT_FALSE(sim.summaries()[0].crashed);

  // yield_distance_m = 0: never waits, walks into the hovering drone.
  world.people[0].yield_distance_m = 0.0;
  ScriptedController hover(take_off_and_fly(0.0f, 0.0));
  Simulation sim2(world, config, &hover);
  sim2.run();
  const FlightSummary s = sim2.summaries()[0];
  EXPECT_TRUE(s.crashed);
  EXPECT_EQ(s.crash_kind, CrashKind::kPerson);
  EXPECT_EQ(s.crash_with, "walker");
  EXPECT_EQ(s.crash_cause, "person 'walker'");
}

TEST(Engine, TriggeredPersonStepsInWhenADroneComesCloseAndIsHit) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  Person jumper = walker({{5.0, 1.0}, {5.0, 0.0}});
  jumper.name = "jumper";
  jumper.speed_mps = 2.0;
  jumper.radius_m = 0.2;
  jumper.trigger_distance_m = 1.0;
  world.people.push_back(jumper);
  ScriptedController controller(take_off_and_fly(1.0f));
  Simulation sim(world, quiet_config(30.0), &controller);
  double drone_x_at_trigger = -1.0;
  while (sim.step()) {
    if (drone_x_at_trigger < 0.0 && sim.person_positions()[0].y < 1.0) {
      drone_x_at_trigger = sim.drone(0).truth().position.x;
    }
  }
  // Waited until the drone's centre was within 1 m of (5, 0).
  EXPECT_NEAR(drone_x_at_trigger, 4.0, 0.02);
  const FlightSummary s = sim.summaries()[0];
  EXPECT_TRUE(s.crashed);
  EXPECT_EQ(s.crash_kind, CrashKind::kPerson);
  EXPECT_EQ(s.crash_with, "jumper");
  EXPECT_EQ(s.crash_cause, "person 'jumper'");
  EXPECT_NEAR(sim.person_positions()[0].x, 5.0, 1e-9);
  EXPECT_NEAR(sim.person_positions()[0].y, 0.0, 1e-9);  // walked once and stays
  EXPECT_NEAR(s.crash_position.x, 5.0 - 0.2 - kBodyRadiusM, 0.02);
}

TEST(Engine, ATallFlightOverAShortPersonDoesNotCrash) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  Person child = walker({{3.0, 0.0}, {3.0, 0.5}});
  child.height_m = 0.4;
  child.speed_mps = 0.01;
  world.people.push_back(child);
  ScriptedController controller(take_off_and_fly(1.0f));
  Simulation sim(world, quiet_config(8.0), &controller);
  sim.run();
  EXPECT_FALSE(sim.summaries()[0].crashed);
  EXPECT_GT(sim.drone(0).truth().position.x, 3.5);
}

// --- metrics -----------------------------------------------------------------------------------

TEST(Engine, MetricsOfAStraightFlight) {
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  world.regions.push_back({"mid", {{1.0, -1.0}, {2.0, -1.0}, {2.0, 1.0}, {1.0, 1.0}}, 0});
  world.regions.push_back({"far", {{1.0, 5.0}, {2.0, 5.0}, {2.0, 6.0}, {1.0, 6.0}}, 0});
  world.regions.push_back({"start", {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}, 0});
  ScriptedController controller(
      take_off_and_fly(1.0f, 7.0, [](double, const DroneUplink& up, auto* out) {
        out->push_back(command(up.drone_id, CommandMode::kLand));
      }));
  Simulation sim(world, quiet_config(30.0), &controller);
  double takeoff_s = -1.0, touchdown_s = -1.0, max_speed = 0.0;
  while (!sim.finished()) {
    const double t = sim.time_s();
    sim.step();
    if (takeoff_s < 0.0 && sim.drone(0).airborne()) takeoff_s = t;
    if (takeoff_s >= 0.0 && touchdown_s < 0.0 && !sim.drone(0).airborne())
      touchdown_s = sim.time_s();
    max_speed = std::max(max_speed, norm(sim.drone(0).truth().velocity_mps));
  }
  const FlightSummary s = sim.summaries()[0];
  const DroneTruth& end = sim.drone(0).truth();
  const double straight_m = std::hypot(end.position.x, end.position.y);
  ASSERT_GT(straight_m, 4.0);
  EXPECT_NEAR(s.distance_m, straight_m, 0.02 * straight_m);
  EXPECT_GE(s.distance_m, straight_m - 1e-9);
  EXPECT_NEAR(s.distance_estimate_m, s.distance_m, 0.05 * s.distance_m);
  EXPECT_NEAR(s.flight_time_s, touchdown_s - takeoff_s, 1e-9);
  EXPECT_GT(s.flight_time_s, 9.0);  // ~2.2 s up, 4.8 s flying, ~2.4 s down
  EXPECT_LT(s.flight_time_s, 10.5);
  EXPECT_DOUBLE_EQ(s.mean_speed_mps, s.distance_m / s.flight_time_s);
  EXPECT_NEAR(s.max_speed_mps, max_speed, 1e-9);
  EXPECT_NEAR(s.max_speed_mps, 1.0, 0.06);
  EXPECT_EQ(s.landing_reason, LandingReason::kLandCommand);
  EXPECT_FALSE(s.stop_distance_m.has_value());  // nothing ahead when it stopped
  EXPECT_EQ(s.min_clearance_m, 2.0);            // nothing within the 2 m search: reported as 2 m
  EXPECT_EQ(s.regions_reached, (std::vector<std::string>{"start", "mid"}));
  ASSERT_TRUE(sim.tracks()[0].land_position.has_value());
  EXPECT_NEAR(sim.tracks()[0].land_position->x, end.position.x, 1e-9);
  // Track samples at 20 Hz, ground truth.
  const std::vector<PlotTrack> tracks = sim.tracks();
  const std::vector<TrackPoint>& points = tracks[0].points;
  ASSERT_GT(points.size(), 150u);
  EXPECT_NEAR(points[1].t_s - points[0].t_s, 0.05, 1e-9);
}

TEST(Engine, ClearanceAndStopDistanceOfABrakingRun) {
  const World world = wall_world(3.0);
  // Streams 1 m/s until the drone passes x = 1.9, then 0.
  double brake_at_x = -1.0;
  Simulation* simp = nullptr;
  ScriptedController braking([&](double t, const DroneUplink& up, auto* out) {
    if (!up.state) return;
    if (up.state->flight_mode == FlightMode::kLanded && t < 1.0) {
      out->push_back(command(1, CommandMode::kTakeOff));
      return;
    }
    if (up.state->flight_mode != FlightMode::kFlying) return;
    const double x = simp->drone(0).truth().position.x;
    if (brake_at_x < 0.0 && x >= 1.9) brake_at_x = x;
    if (t > 12.0) {
      out->push_back(command(1, CommandMode::kLand));
    } else {
      out->push_back(command(1, CommandMode::kVelocity, brake_at_x < 0.0 ? 1.0f : 0.0f));
    }
  });
  Simulation sim(world, quiet_config(30.0), &braking);
  simp = &sim;
  double max_x = -1.0;
  while (sim.step()) max_x = std::max(max_x, sim.drone(0).truth().position.x);
  const FlightSummary s = sim.summaries()[0];
  ASSERT_GT(brake_at_x, 1.9);
  EXPECT_FALSE(s.crashed);
  EXPECT_GT(max_x, brake_at_x + 0.2);  // braking distance at 3.6 m/s^2 plus the lags
  EXPECT_NEAR(s.min_clearance_m, 3.0 - max_x - kBodyRadiusM, 0.01);
  ASSERT_TRUE(s.stop_distance_m.has_value());
  // Measured from the sensor, over the stop and the settling after it (the creep that the
  // post-braking estimate error causes is a few centimetres).
  EXPECT_GE(*s.stop_distance_m, 3.0 - max_x - kMountForwardM - 1e-3);
  EXPECT_NEAR(*s.stop_distance_m, 3.0 - max_x - kMountForwardM, 0.02);
  EXPECT_EQ(s.landing_reason, LandingReason::kLandCommand);
}

// --- determinism -------------------------------------------------------------------------------

void expect_same_summary(const FlightSummary& a, const FlightSummary& b) {
  EXPECT_EQ(a.drone_id, b.drone_id);
  EXPECT_EQ(a.crashed, b.crashed);
  EXPECT_EQ(a.crash_cause, b.crash_cause);
  EXPECT_EQ(a.crash_kind, b.crash_kind);
  EXPECT_EQ(a.crash_material, b.crash_material);
  EXPECT_EQ(a.crash_with, b.crash_with);
  EXPECT_EQ(a.crash_time_s, b.crash_time_s);
  EXPECT_EQ(a.crash_position, b.crash_position);
  EXPECT_EQ(a.landing_reason, b.landing_reason);
  EXPECT_EQ(a.airborne_at_end, b.airborne_at_end);
  EXPECT_EQ(a.flight_time_s, b.flight_time_s);
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.distance_estimate_m, b.distance_estimate_m);
  EXPECT_EQ(a.mean_speed_mps, b.mean_speed_mps);
  EXPECT_EQ(a.max_speed_mps, b.max_speed_mps);
  EXPECT_EQ(a.min_clearance_m, b.min_clearance_m);
  EXPECT_EQ(a.stop_distance_m, b.stop_distance_m);
  EXPECT_EQ(a.regions_reached, b.regions_reached);
  EXPECT_EQ(a.depth_frames, b.depth_frames);
  EXPECT_EQ(a.commands, b.commands);
}

void expect_same_track(const PlotTrack& a, const PlotTrack& b) {
  EXPECT_EQ(a.drone_id, b.drone_id);
  EXPECT_EQ(a.crash_position, b.crash_position);
  EXPECT_EQ(a.crash_cause, b.crash_cause);
  EXPECT_EQ(a.land_position, b.land_position);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_EQ(a.points[i].t_s, b.points[i].t_s) << i;
    ASSERT_EQ(a.points[i].position, b.points[i].position) << i;
    ASSERT_EQ(a.points[i].speed_mps, b.points[i].speed_mps) << i;
  }
}

/// A small room with a few boxes and two spawns: cheap, but the policy has to steer.
World small_room() {
  World w = open_world({Spawn{{0.5, 0.5}, 30.0, 0}, Spawn{{0.5, 2.5}, -30.0, 0}});
  w.name = "small-room";
  w.obstacles.push_back(box("south", {-0.2, -0.2}, {4.2, 0.0}, Material::kWhite, 2.0));
  w.obstacles.push_back(box("north", {-0.2, 3.0}, {4.2, 3.2}, Material::kWhite, 2.0));
  w.obstacles.push_back(box("west", {-0.2, 0.0}, {0.0, 3.0}, Material::kWhite, 2.0));
  w.obstacles.push_back(box("east", {4.0, 0.0}, {4.2, 3.0}, Material::kWhite, 2.0));
  w.obstacles.push_back(box("crate", {2.0, 1.2}, {2.6, 1.8}, Material::kBrown, 0.8));
  w.run.steering = true;
  w.run.duration_s = 10.0;
  return w;
}

TEST(Engine, SameSeedGivesIdenticalRunsAndAnotherSeedDiffers) {
  const World world = small_room();
  RunOptions options;
  options.drones = 2;
  options.seed = 11;
  options.duration_s = 8.0;
  const RunResult a = run_paper_flight(world, options);
  const RunResult b = run_paper_flight(world, options);
  ASSERT_EQ(a.summaries.size(), 2u);
  ASSERT_EQ(b.summaries.size(), 2u);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  for (std::size_t i = 0; i < 2; ++i) {
    expect_same_summary(a.summaries[i], b.summaries[i]);
    expect_same_track(a.tracks[i], b.tracks[i]);
    EXPECT_GT(a.summaries[i].depth_frames, 100u);
    EXPECT_GT(a.summaries[i].distance_m, 1.0);
  }
  options.seed = 12;
  const RunResult c = run_paper_flight(world, options);
  ASSERT_EQ(c.summaries.size(), 2u);
  EXPECT_NE(c.summaries[0].distance_m, a.summaries[0].distance_m);
  EXPECT_NE(c.summaries[1].distance_m, a.summaries[1].distance_m);
}

TEST(Engine, SweepResultsDoNotDependOnTheNumberOfJobs) {
  const World world = small_room();
  SweepOptions options;
  options.vmax_mps = {0.5, 1.5};
  options.flights = 3;
  options.duration_s = 4.0;
  options.jobs = 1;
  int progress_calls = 0, last_done = 0;
  const auto one = run_sweep(world, options, [&](int done, int total) {
    ++progress_calls;
    last_done = done;
    EXPECT_EQ(total, 6);
  });
  EXPECT_EQ(progress_calls, 6);
  EXPECT_EQ(last_done, 6);
  options.jobs = 3;
  const auto three = run_sweep(world, options);
  ASSERT_EQ(one.size(), 2u);
  ASSERT_EQ(three.size(), 2u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    const SweepRow& a = one[i];
    const SweepRow& b = three[i];
    EXPECT_EQ(a.vmax_mps, options.vmax_mps[i]);
    EXPECT_EQ(a.flights, 3);
    EXPECT_EQ(a.vmax_mps, b.vmax_mps);
    EXPECT_EQ(a.flights, b.flights);
    EXPECT_EQ(a.crash_free, b.crash_free);
    EXPECT_EQ(a.crash_free_rate, b.crash_free_rate);
    EXPECT_EQ(a.mean_flight_time_s, b.mean_flight_time_s);
    EXPECT_EQ(a.mean_distance_m, b.mean_distance_m);
    EXPECT_EQ(a.mean_time_until_crash_s, b.mean_time_until_crash_s);
    EXPECT_EQ(a.mean_distance_until_crash_m, b.mean_distance_until_crash_m);
    EXPECT_EQ(a.mean_flight_time_ok_s, b.mean_flight_time_ok_s);
    EXPECT_EQ(a.mean_distance_ok_m, b.mean_distance_ok_m);
    EXPECT_EQ(a.crash_causes, b.crash_causes);
    EXPECT_GT(a.mean_distance_m, 0.5);
  }
  // Each flight is the run_paper_flight with spawn k and seed base + k.
  RunOptions run;
  run.vmax_mps = 1.5;
  run.duration_s = 4.0;
  run.seed = options.base_seed + 1;
  run.spawn_offset = 1;
  RunResult r1 = run_paper_flight(world, run);
  run.seed = options.base_seed;
  run.spawn_offset = 0;
  RunResult r0 = run_paper_flight(world, run);
  run.seed = options.base_seed + 2;
  run.spawn_offset = 2;
  RunResult r2 = run_paper_flight(world, run);
  const double mean_distance =
      (r0.summaries[0].distance_m + r1.summaries[0].distance_m + r2.summaries[0].distance_m) / 3.0;
  EXPECT_NEAR(one[1].mean_distance_m, mean_distance, 1e-9);
}

// --- configuration errors ----------------------------------------------------------------------

testing::AssertionResult refused(const World& world, const SimConfig& config,
                                 const std::string& field) {
  try {
    Simulation sim(world, config, nullptr);
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    if (what.rfind(field + ":", 0) != 0) {
      return testing::AssertionFailure() << "expected '" << field << ": ...', got '" << what << "'";
    }
    return testing::AssertionSuccess() << what;
  }
  return testing::AssertionFailure() << "accepted";
}

TEST(Engine, ValidateNamesTheBadField) {
  const World world = wall_world(3.0);
  const SimConfig ok;
  EXPECT_NO_THROW(ok.validate(world));
  SimConfig c = ok;
  c.drones = 2;
  EXPECT_TRUE(refused(world, c, "drones"));
  try {
    c.validate(world);
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("only 1 spawns"), std::string::npos) << e.what();
  }
  c = ok;
  c.drones = 0;
  EXPECT_TRUE(refused(world, c, "drones"));
  World no_spawns = world;
  no_spawns.spawns.clear();
  EXPECT_TRUE(refused(no_spawns, ok, "world.spawns"));
  c = ok;
  c.tof.rate_hz = 7.0;  // 300 / 7 ticks per frame
  EXPECT_TRUE(refused(world, c, "tof.rate_hz"));
  c = ok;
  c.tof.rate_hz = 20.0;  // above the 8x8 maximum
  EXPECT_TRUE(refused(world, c, "tof.rate_hz"));
  c = ok;
  c.state_rate_hz = 7.0;
  EXPECT_TRUE(refused(world, c, "state_rate_hz"));
  c.state_rate_hz = 0.0;
  EXPECT_TRUE(refused(world, c, "state_rate_hz"));
  c = ok;
  c.tick_hz = 20.0;
  EXPECT_TRUE(refused(world, c, "tick_hz"));
  c = ok;
  c.max_time_s = 0.0;
  EXPECT_TRUE(refused(world, c, "max_time_s"));
  c = ok;
  c.track_rate_hz = 0.0;
  EXPECT_TRUE(refused(world, c, "track_rate_hz"));
  c.track_rate_hz = 600.0;
  EXPECT_TRUE(refused(world, c, "track_rate_hz"));
  c = ok;
  c.first_drone_id = 65535;
  c.drones = 1;
  EXPECT_NO_THROW(c.validate(world));
  World two = open_world({Spawn{{0.0, 0.0}, 0.0, 0}, Spawn{{1.0, 0.0}, 0.0, 0}});
  c.drones = 2;
  EXPECT_TRUE(refused(two, c, "first_drone_id"));
  // Other rates that divide the tick are fine.
  c = ok;
  c.tick_hz = 600.0;
  c.tof.rate_hz = 10.0;
  c.state_rate_hz = 50.0;
  EXPECT_NO_THROW(c.validate(world));
}

// --- PaperController ---------------------------------------------------------------------------

idl::DroneState state(std::uint16_t id, FlightMode mode, float battery_v = 4.0f) {
  idl::DroneState s{};
  s.drone_id = id;
  s.flight_mode = mode;
  s.battery_v = battery_v;
  return s;
}

/// A frame with nothing in view (every zone "no target").
idl::DepthFrame empty_frame(std::uint16_t id) {
  idl::DepthFrame f{};
  f.drone_id = id;
  f.resolution = 8;
  f.status.fill(255);
  return f;
}

/// A frame with a close obstacle over the left half of the view (col 0 = the drone's left).
idl::DepthFrame obstacle_left_frame(std::uint16_t id, std::int16_t distance_mm) {
  idl::DepthFrame f = empty_frame(id);
  for (int row = 0; row < 8; ++row) {
    for (int col = 0; col < 4; ++col) {
      const auto i = static_cast<std::size_t>(row * 8 + col);
      f.distance_mm[i] = distance_mm;
      f.nb_target[i] = 1;
      f.status[i] = 5;
    }
  }
  return f;
}

/// Feeds one exchange and returns the commands. The messages carry the drone's clock, as the
/// engine stamps them (the controller keeps time by the stamps).
std::vector<idl::Command> feed(PaperController& c, double t_s, std::vector<DroneUplink> ups) {
  const auto now_ns = static_cast<std::uint64_t>(std::llround(t_s * 1e9));
  std::vector<idl::DroneState> states;
  std::vector<idl::DepthFrame> frames;
  states.reserve(ups.size());
  frames.reserve(ups.size());
  for (DroneUplink& up : ups) {
    if (up.state) {
      states.push_back(*up.state);
      states.back().stamp_ns = now_ns;
      up.state = &states.back();
    }
    if (up.depth) {
      frames.push_back(*up.depth);
      frames.back().drone_stamp_ns = now_ns;
      up.depth = &frames.back();
    }
  }
  std::vector<idl::Command> out;
  c.exchange(now_ns, ups, &out);
  return out;
}

TEST(PaperController, TakesOffOnceWhenItSeesALandedDrone) {
  PaperControllerConfig config;
  config.params.default_height_m = 0.7f;
  PaperController c(config);
  const idl::DroneState landed = state(3, FlightMode::kLanded);
  auto out = feed(c, 0.0, {{3, nullptr, &landed}});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].mode, CommandMode::kTakeOff);
  EXPECT_EQ(out[0].drone_id, 3);
  EXPECT_EQ(out[0].source_id, 1);
  EXPECT_FLOAT_EQ(out[0].z_m, 0.7f);
  EXPECT_TRUE(feed(c, 0.01, {{3, nullptr, &landed}}).empty());  // only once
  // A frame before the drone flies is not acted on.
  const idl::DepthFrame frame = empty_frame(3);
  EXPECT_TRUE(feed(c, 0.02, {{3, &frame, &landed}}).empty());
  const idl::DroneState taking_off = state(3, FlightMode::kTakingOff);
  EXPECT_TRUE(feed(c, 0.03, {{3, &frame, &taking_off}}).empty());
  ASSERT_NE(c.stats(3), nullptr);
  EXPECT_EQ(c.stats(3)->frames, 0u);
  EXPECT_EQ(c.stats(4), nullptr);
}

TEST(PaperController, SendsOneVelocityCommandPerDepthFrame) {
  PaperController c(PaperControllerConfig{});
  const idl::DroneState flying1 = state(1, FlightMode::kFlying);
  const idl::DroneState flying2 = state(2, FlightMode::kFlying);
  const idl::DepthFrame f1 = empty_frame(1), f2 = empty_frame(2);
  EXPECT_TRUE(feed(c, 0.0, {{1, nullptr, &flying1}, {2, nullptr, &flying2}}).empty());
  std::uint32_t last_seq = 0;
  float last_vx = 0.0f;
  for (int k = 1; k <= 30; ++k) {
    const double t = k / 15.0;
    auto out = feed(c, t, {{1, &f1, nullptr}, {2, &f2, k % 2 == 0 ? &flying2 : nullptr}});
    ASSERT_EQ(out.size(), 2u) << "frame " << k;
    EXPECT_EQ(out[0].drone_id, 1);
    EXPECT_EQ(out[1].drone_id, 2);
    for (const auto& cmd : out) {
      EXPECT_EQ(cmd.mode, CommandMode::kVelocity);
      EXPECT_EQ(cmd.source_id, 1);
      EXPECT_EQ(cmd.stamp_ns, static_cast<std::uint64_t>(std::llround(t * 1e9)));
      EXPECT_NEAR(cmd.z_m, 0.6f, 0.01f);
    }
    EXPECT_GT(out[0].seq, last_seq);
    last_seq = out[0].seq;
    EXPECT_GE(out[0].vx_mps, last_vx);  // accelerating into free space
    last_vx = out[0].vx_mps;
    // States alone produce nothing.
    EXPECT_TRUE(feed(c, t + 0.01, {{1, nullptr, &flying1}}).empty());
  }
  EXPECT_NEAR(last_vx, 1.0f, 1e-3f);  // max_vx_mps
  EXPECT_EQ(c.stats(1)->frames, 30u);
  EXPECT_EQ(c.stats(2)->frames, 30u);
}

/// Flies frames at 15 Hz from t = 0 with a constant battery reading; returns the time of the
/// land command (-1: none within `seconds`) and counts the velocity commands before it.
double land_time(PaperController& c, float battery_v, double seconds, int* velocity_commands,
                 int* after_land = nullptr) {
  const idl::DroneState s = state(1, FlightMode::kFlying, battery_v);
  const idl::DepthFrame f = empty_frame(1);
  double landed_at = -1.0;
  for (int k = 0; k <= static_cast<int>(seconds * 15.0); ++k) {
    const double t = k / 15.0;
    for (const auto& cmd : feed(c, t, {{1, &f, &s}})) {
      if (cmd.mode == CommandMode::kVelocity) {
        if (landed_at < 0.0) {
          ++*velocity_commands;
        } else if (after_land) {
          ++*after_land;
        }
      }
      if (cmd.mode == CommandMode::kLand) {
        if (landed_at >= 0.0 && after_land) ++*after_land;
        if (landed_at < 0.0) landed_at = t;
      }
    }
  }
  return landed_at;
}

TEST(PaperController, LandsAfterFiveSecondsBelowTheLowVoltage) {
  PaperController c(PaperControllerConfig{});
  int velocity = 0, after = 0;
  const double t = land_time(c, 3.1f, 10.0, &velocity, &after);
  EXPECT_GE(t, 5.0);
  EXPECT_LT(t, 5.0 + 1.5 / 15.0);
  EXPECT_EQ(velocity, 75);  // frames 0..74 flew
  EXPECT_EQ(after, 0);      // nothing after the land command
  // Above the threshold it keeps flying.
  PaperController ok(PaperControllerConfig{});
  velocity = 0;
  EXPECT_LT(land_time(ok, 3.25f, 10.0, &velocity), 0.0);
  EXPECT_EQ(velocity, 151);
}

TEST(PaperController, ABatteryDipShorterThanFiveSecondsDoesNotLand) {
  PaperController c(PaperControllerConfig{});
  const idl::DepthFrame f = empty_frame(1);
  for (int k = 0; k < 15 * 12; ++k) {
    const double t = k / 15.0;
    const float v = std::fmod(t, 6.0) < 4.0 ? 3.1f : 3.3f;  // 4 s low, 2 s fine, repeat
    const idl::DroneState s = state(1, FlightMode::kFlying, v);
    for (const auto& cmd : feed(c, t, {{1, &f, &s}})) {
      ASSERT_EQ(cmd.mode, CommandMode::kVelocity) << "t=" << t;
    }
  }
}

TEST(PaperController, FlightTimerLandsAfterTheGivenTime) {
  PaperControllerConfig config;
  config.flight_time_s = 2.0;
  PaperController c(config);
  int velocity = 0;
  const double t = land_time(c, 4.0f, 5.0, &velocity);
  EXPECT_GE(t, 2.0);
  EXPECT_LT(t, 2.0 + 1.5 / 15.0);
  EXPECT_EQ(velocity, 30);
}

TEST(PaperController, SteeringOffZeroesTheYawRate) {
  const idl::DroneState s = state(1, FlightMode::kFlying);
  const idl::DepthFrame f = obstacle_left_frame(1, 900);
  auto last_command = [&](bool steering) {
    PaperControllerConfig config;
    config.steering = steering;
    PaperController c(config);
    idl::Command last{};
    for (int k = 0; k < 10; ++k) {
      auto out = feed(c, k / 15.0, {{1, &f, &s}});
      EXPECT_EQ(out.size(), 1u);
      if (!out.empty()) last = out.back();
    }
    return last;
  };
  const idl::Command steered = last_command(true);
  const idl::Command straight = last_command(false);
  EXPECT_EQ(steered.mode, CommandMode::kVelocity);
  EXPECT_GT(std::abs(steered.yaw_rate_dps), 1.0f);  // the policy turns away
  EXPECT_EQ(straight.yaw_rate_dps, 0.0f);
  EXPECT_EQ(straight.vx_mps, steered.vx_mps);  // only the yaw rate is touched
  EXPECT_EQ(straight.z_m, steered.z_m);
}

TEST(PaperController, FliesTheWallWorldThroughTheEngine) {
  const World world = wall_world(3.5);
  SimConfig config;
  config.max_time_s = 30.0;
  config.flight_time_s = 8.0;
  PaperControllerConfig cc;
  cc.steering = false;
  cc.flight_time_s = 8.0;
  PaperController controller(cc);
  Simulation sim(world, config, &controller);
  sim.run();
  const FlightSummary s = sim.summaries()[0];
  EXPECT_FALSE(s.crashed) << s.crash_cause;
  EXPECT_EQ(s.landing_reason, LandingReason::kFlightTimer);
  ASSERT_TRUE(s.stop_distance_m.has_value());
  EXPECT_GT(*s.stop_distance_m, 0.1);
  EXPECT_LT(*s.stop_distance_m, 0.7);
  EXPECT_EQ(controller.stats(1)->frames + 2, s.commands);  // + the take-off and the land
  EXPECT_NEAR(s.max_speed_mps, 1.0, 0.1);
}

TEST(Engine, ControllerIsCalledEveryTickEvenWithoutNews) {
  // A free-running transport must be able to hand over commands that arrived between frames.
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  ScriptedController controller;
  Simulation sim(world, quiet_config(1.0), &controller);
  sim.run();
  EXPECT_EQ(static_cast<std::uint64_t>(controller.calls), sim.tick());
}

TEST(Engine, BackSensorLooksBackAndSaysSo) {
  // A person stands 1.5 m behind the drone; only a sensor mounted at 180 deg sees them.
  World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  Person p;
  p.name = "behind";
  p.waypoints = {{-1.5, 0.0}, {-1.5, 0.1}};
  p.start_delay_s = 1e6;  // stands still
  world.people.push_back(p);
  for (const double mount_deg : {0.0, 180.0}) {
    SimConfig config = quiet_config(4.0);
    config.tof.mount_yaw_deg = mount_deg;
    config.tof.realistic = false;
    ScriptedController controller(take_off_and_fly(0.0f));
    Simulation sim(world, config, &controller);
    sim.run();
    int frames = 0, person_zones = 0;
    for (const Received& r : controller.log) {
      if (!r.depth) continue;
      EXPECT_EQ(r.depth->sensor, mount_deg > 90.0 ? idl::Sensor::kBack : idl::Sensor::kFront);
      if (r.now_ns < 3'000'000'000u) continue;  // climbing
      ++frames;
      // The middle rows look level: the floor is far beyond range there, the person's front
      // is ~1.25 m from the sensor.
      for (int z = 3 * 8; z < 5 * 8; ++z) {
        const auto zi = static_cast<std::size_t>(z);
        if (r.depth->nb_target[zi] == 1 && r.depth->distance_mm[zi] > 1100 &&
            r.depth->distance_mm[zi] < 1400) {
          ++person_zones;
        }
      }
    }
    ASSERT_GT(frames, 5);
    if (mount_deg > 90.0) {
      EXPECT_GT(person_zones, frames) << "the back sensor should see the person";
    } else {
      EXPECT_EQ(person_zones, 0) << "the front sensor cannot see behind";
    }
  }
}

TEST(RunSweep, AFlightThatThrowsStopsTheSweepAndTheErrorReachesTheCaller) {
  const World world = wall_world(3.5);
  for (const int jobs : {1, 3}) {
    SweepOptions options;
    options.vmax_mps = {1.0, 2.0};
    options.flights = 3;
    options.jobs = jobs;
    options.duration_s = -100.0;  // max_time_s < 0: every flight's configuration is refused
    EXPECT_THROW((void)run_sweep(world, options), ConfigError) << "jobs " << jobs;
  }
}

TEST(SimConfig, NegativeSpawnOffsetAndImpossibleDroneParametersAreRefused) {
  const World world = open_world({Spawn{{0.0, 0.0}, 0.0, 0}});
  SimConfig config;
  config.spawn_offset = -1;
  EXPECT_THROW(config.validate(world), ConfigError);
  config = SimConfig{};
  config.drone.velocity_tau_s = 0.0;
  try {
    config.validate(world);
    ADD_FAILURE() << "accepted a zero velocity time constant";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_tau_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tofpilot::sim
