// SPDX-License-Identifier: Apache-2.0
// The lockstep engine: N drones in one world, a fixed tick, the sensor and state schedules,
// people, collisions, and the per-drone flight metrics. Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/controller.hpp"
#include "tofpilot/sim/drone_model.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/scene.hpp"
#include "tofpilot/sim/tof_emulator.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {

struct SimConfig {
  int drones = 1;
  std::uint64_t seed = 7;
  double tick_hz = 300.0;        ///< physics and scheduling tick; sensor/state rates divide it
  double state_rate_hz = 100.0;  ///< DroneState publication
  double max_time_s = 60.0;      ///< the run stops here even if drones still fly (inf: never)
  /// true: a flight, over once every drone has flown and is down again. false: a service
  /// (`sim serve --realtime`, `--crtp-udp`): drones may take off again after landing, and the
  /// run goes on to max_time_s or until its owner stops stepping it.
  bool end_when_all_down = true;
  /// Flight timer the controller was given (0 = none): only to name the landing reason.
  double flight_time_s = 0.0;
  double track_rate_hz = 20.0;  ///< trajectory samples kept for plots and metrics
  /// At most this many track samples per drone (0 = all): at the cap the older half is
  /// dropped. Service runs set it, so that a run without end keeps bounded memory.
  std::size_t max_track_points = 0;
  int spawn_offset = 0;  ///< drone i takes off from spawns[(i + offset) % spawns]
  double spawn_jitter_m = 0.0;
  double spawn_yaw_jitter_deg = 0.0;
  DroneParams drone{};
  TofConfig tof{};
  /// Drone i has id first_drone_id + i on the topics.
  std::uint16_t first_drone_id = 1;
  /// false: drones still see each other but pass through each other (load tests that need
  /// every drone airborne for the whole run).
  bool drone_collisions = true;

  /// Throws ConfigError naming the field.
  void validate(const World& world) const;
};

/// What a drone crashed into.
enum class CrashKind : std::uint8_t {
  kNone,      ///< no crash
  kObstacle,  ///< a static obstacle of the world (FlightSummary::crash_material says which kind)
  kCeiling,
  kPerson,
  kDrone,
  kFall,  ///< the commander watchdog stopped the motors too high up to land
};
/// "", "obstacle", "ceiling", "person", "drone", "fall".
[[nodiscard]] std::string_view to_string(CrashKind k) noexcept;

/// Why a drone that flew came down without crashing.
enum class LandingReason : std::uint8_t {
  kNone,           ///< crashed, still flying, or never took off
  kLandCommand,    ///< the avoidance participant said land
  kGroundCommand,  ///< the ground station said land (source 0)
  kFlightTimer,    ///< the avoidance core's flight timer ran out
  kBatteryLow,     ///< landed below the low-voltage threshold
  kEmergencyStop,
  kWatchdog,  ///< the commander watchdog stopped the motors low enough to land
};
/// "", "land_command", "ground_command", "flight_timer", "battery_low", "emergency_stop",
/// "watchdog" (the `sim run --json` landing_reason).
[[nodiscard]] std::string_view to_string(LandingReason r) noexcept;

/// Per-drone result of a run: the `sim run --json` object.
struct FlightSummary {
  std::uint16_t drone_id = 0;
  bool crashed = false;
  CrashKind crash_kind = CrashKind::kNone;
  Material crash_material = Material::kBrown;  ///< of the obstacle (kObstacle only)
  /// The obstacle's or person's name in the world, the other drone's id; "" otherwise.
  std::string crash_with;
  /// The crash in words, for people: "obstacle 'board' (glass)", "person 'walker'", "drone 2",
  /// "ceiling", "fall: ..."
  std::string crash_cause;
  double crash_time_s = 0.0;
  Vec2 crash_position{};
  LandingReason landing_reason = LandingReason::kNone;
  bool airborne_at_end = false;      ///< still flying when the run's time ran out
  double flight_time_s = 0.0;        ///< take-off to touch-down, crash or end of run
  double distance_m = 0.0;           ///< ground-truth path length
  double distance_estimate_m = 0.0;  ///< from the drone's own estimate (the paper's measure)
  double mean_speed_mps = 0.0;
  double max_speed_mps = 0.0;
  /// Time the flow sensor could not follow the ground (hard braking fast and low): its
  /// velocity estimate was wrong then.
  double flow_lost_s = 0.0;
  double max_tilt_deg = 0.0;     ///< the body's largest tilt (the attitude loop overshoots 20 deg)
  double min_clearance_m = 0.0;  ///< closest approach of the body to anything (<= 0: contact)
  /// Braking runs: the closest distance from the sensor to what is ahead, from the first stop
  /// (speed < 0.1 m/s after > 0.5 m/s) until 2 s later (braking and settling); nullopt if the
  /// drone never stopped.
  std::optional<double> stop_distance_m;
  std::vector<std::string> regions_reached;
  std::uint64_t depth_frames = 0;
  std::uint64_t commands = 0;
};

/// How sweeps and `sim run --json` name a crash: the obstacle's material ("glass", "white", ...)
/// for an obstacle, else to_string(crash_kind); "" without a crash.
[[nodiscard]] std::string crash_label(const FlightSummary& s);

class Simulation {
 public:
  /// `world` and `controller` must outlive the simulation. Throws ConfigError for a
  /// bad configuration (more drones than spawns, impossible rates).
  Simulation(const World& world, const SimConfig& config, Controller* controller);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Advances one tick. Returns false once the run is over: every drone has flown and is down
  /// again (landed or crashed; only with end_when_all_down), or max_time_s is reached (a drone
  /// that never takes off keeps the run going until then).
  bool step();
  /// Steps to the end; `progress` is called once per simulated second with the time.
  void run(const std::function<void(double sim_time_s)>& progress = {});

  [[nodiscard]] std::uint64_t tick() const noexcept;
  [[nodiscard]] double time_s() const noexcept;
  [[nodiscard]] std::uint64_t time_ns() const noexcept;
  [[nodiscard]] bool finished() const noexcept;
  [[nodiscard]] int drone_count() const noexcept;
  [[nodiscard]] const DroneModel& drone(int index) const;
  [[nodiscard]] const Scene& scene() const noexcept;
  [[nodiscard]] std::vector<FlightSummary> summaries() const;
  [[nodiscard]] std::vector<PlotTrack> tracks() const;
  /// Positions of the people now (index = World::people index).
  [[nodiscard]] std::vector<Vec2> person_positions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofpilot::sim
