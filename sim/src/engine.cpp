// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "tofpilot/sim/config_error.hpp"

namespace tofpilot::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNearSearchM = 0.3;     // per-tick clearance search (crashes, close approach)
constexpr double kFarSearchM = 2.0;      // per-sample clearance search
constexpr double kStoppedMps = 0.1;      // "stopped" for the braking metric
constexpr double kBrakeFromMps = 0.5;    // ... after having flown at least this fast
constexpr double kSafeDropM = 0.15;      // a motor stop above this is a fall, not a landing
constexpr double kStopWindowS = 2.0;     // stop distance: braking and settling
constexpr double kDroneHashCellM = 1.0;  // drone-drone collision hash

std::string quoted(const std::string& s) { return "'" + s + "'"; }

struct PersonState {
  Vec2 position{};
  double dwell_until_s = 0.0;
  std::size_t next_waypoint = 1;
  bool walking = false;
  bool done = false;
};

struct DroneRecord {
  DroneRecord(const DroneParams& p, Vec2 spawn, double yaw, double floor_z, std::uint64_t seed,
              int index, const TofConfig& tof)
      : model(p, spawn, yaw, floor_z, seed, index),
        tof_emulator(tof, seed * 1000003u + 17u * static_cast<std::uint64_t>(index)) {}
  DroneModel model;
  TofEmulator tof_emulator;
  std::uint16_t id = 0;
  std::uint64_t frame_phase_ticks = 0;  // this sensor's offset inside the frame period
  std::uint32_t depth_seq = 0;
  std::uint32_t state_seq = 0;
  bool pending_frame = false;
  idl::DepthFrame frame{};
  idl::DroneState state{};
  // Metrics.
  bool took_off = false;
  bool down = false;           // flew and is now landed or crashed
  bool down_reported = false;  // a state was published after it came down
  double takeoff_s = 0.0;
  double end_s = 0.0;
  double distance_m = 0.0;
  double distance_estimate_m = 0.0;
  double max_speed_mps = 0.0;
  double flow_lost_s = 0.0;
  double max_tilt_rad = 0.0;
  double min_clearance_m = kInf;
  bool braked = false;
  double stop_distance_m = kInf;
  Vec2 last_position{};
  Vec2 last_estimate{};
  LandingReason landing_reason = LandingReason::kNone;
  CrashKind crash_kind = CrashKind::kNone;
  Material crash_material = Material::kBrown;
  std::string crash_with;
  std::string crash_cause;
  double crash_s = 0.0;
  Vec2 crash_position{};
  std::vector<std::string> regions;
  std::uint64_t depth_frames = 0;
  std::uint64_t commands = 0;
  double first_setpoint_s = -1.0;
  double first_stop_s = -1.0;
  PlotTrack track;
};

}  // namespace

void SimConfig::validate(const World& world) const {
  auto fail = [](const std::string& field, const std::string& why) {
    throw ConfigError(field + ": " + why);
  };
  if (drones < 1) fail("drones", "must be at least 1");
  if (world.spawns.empty()) fail("world.spawns", "the world has no spawn");
  if (static_cast<std::size_t>(drones) > world.spawns.size()) {
    fail("drones", std::to_string(drones) + " drones but world '" + world.name + "' has only " +
                       std::to_string(world.spawns.size()) + " spawns");
  }
  if (!(tick_hz >= 50.0 && tick_hz <= 5000.0)) fail("tick_hz", "must be in [50, 5000]");
  tof.validate();
  const double per_frame = tick_hz / tof.rate_hz;
  if (std::abs(per_frame - std::round(per_frame)) > 1e-6) {
    fail("tof.rate_hz", "must divide the " + std::to_string(static_cast<int>(tick_hz)) +
                            " Hz simulation tick (e.g. 15, 12, 10, 60, 30, 20)");
  }
  const double per_state = tick_hz / state_rate_hz;
  if (!(state_rate_hz > 0.0) || std::abs(per_state - std::round(per_state)) > 1e-6) {
    fail("state_rate_hz", "the tick rate must be a multiple of the state rate");
  }
  if (!(max_time_s > 0.0)) fail("max_time_s", "must be > 0 (infinity: no end)");
  if (!(track_rate_hz > 0.0 && track_rate_hz <= tick_hz))
    fail("track_rate_hz", "must be in (0, tick_hz]");
  if (static_cast<int>(first_drone_id) + drones - 1 > 65535)
    fail("first_drone_id", "ids overflow uint16");
  if (spawn_offset < 0) fail("spawn_offset", "must not be negative");
  if (!(spawn_jitter_m >= 0.0) || !(spawn_yaw_jitter_deg >= 0.0)) {
    fail("spawn_jitter", "must not be negative");
  }
  DroneModel::validate(drone);
}

struct Simulation::Impl {
  Impl(const World& w, const SimConfig& c, Controller* ctl)
      : world(w), config(c), controller(ctl), scene(w) {
    config.validate(world);
    ticks_per_frame = static_cast<std::uint64_t>(std::llround(config.tick_hz / config.tof.rate_hz));
    ticks_per_state =
        static_cast<std::uint64_t>(std::llround(config.tick_hz / config.state_rate_hz));
    ticks_per_sample = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(std::llround(config.tick_hz / config.track_rate_hz)));
    latency_ticks = static_cast<std::uint64_t>(std::llround(config.tof.latency_s * config.tick_hz));
    latency_ticks = std::min(latency_ticks, ticks_per_frame - 1);
    max_ticks = std::isfinite(config.max_time_s)
                    ? static_cast<std::uint64_t>(std::llround(config.max_time_s * config.tick_hz))
                    : std::numeric_limits<std::uint64_t>::max();
    dt_s = 1.0 / config.tick_hz;

    Rng spawn_rng = Rng::stream(config.seed, 0x5A5A);
    drones.reserve(static_cast<std::size_t>(config.drones));
    const std::size_t n_spawns = world.spawns.size();
    for (int i = 0; i < config.drones; ++i) {
      const Spawn& s = world.spawns[(static_cast<std::size_t>(i) +
                                     static_cast<std::size_t>(config.spawn_offset)) %
                                    n_spawns];
      Vec2 p = s.position;
      double yaw_deg = s.yaw_deg;
      if (config.spawn_jitter_m > 0.0) {
        p.x += spawn_rng.uniform(-config.spawn_jitter_m, config.spawn_jitter_m);
        p.y += spawn_rng.uniform(-config.spawn_jitter_m, config.spawn_jitter_m);
      }
      if (config.spawn_yaw_jitter_deg > 0.0) {
        yaw_deg += spawn_rng.uniform(-config.spawn_yaw_jitter_deg, config.spawn_yaw_jitter_deg);
      }
      auto rec = std::make_unique<DroneRecord>(config.drone, p, deg_to_rad(yaw_deg),
                                               world.floor_z_m, config.seed, i, config.tof);
      rec->id = static_cast<std::uint16_t>(config.first_drone_id + i);
      rec->frame_phase_ticks =
          static_cast<std::uint64_t>(spawn_rng.uniform() * static_cast<double>(ticks_per_frame));
      rec->last_position = p;
      rec->last_estimate = p;
      rec->track.drone_id = rec->id;
      drones.push_back(std::move(rec));
      id_to_index[drones.back()->id] = i;
    }
    people.resize(world.people.size());
    for (std::size_t i = 0; i < world.people.size(); ++i) {
      people[i].position = world.people[i].waypoints.front();
    }
  }

  double now_s() const noexcept { return static_cast<double>(tick_count) * dt_s; }
  std::uint64_t now_ns() const noexcept {
    return static_cast<std::uint64_t>(
        std::llround(static_cast<double>(tick_count) * 1e9 / config.tick_hz));
  }

  void move_people() {
    const double t = now_s();
    for (std::size_t i = 0; i < people.size(); ++i) {
      const Person& spec = world.people[i];
      PersonState& st = people[i];
      if (st.done) continue;
      if (!st.walking) {
        if (spec.trigger_distance_m) {
          const Vec2 spot = spec.waypoints[1];
          for (const auto& d : drones) {
            if (!d->model.airborne()) continue;
            const Vec2 p{d->model.truth().position.x, d->model.truth().position.y};
            if (norm(p - spot) <= *spec.trigger_distance_m) st.walking = true;
          }
        } else if (t >= spec.start_delay_s) {
          st.walking = true;
        }
        if (!st.walking) continue;
      }
      if (t < st.dwell_until_s) continue;
      if (spec.yield_distance_m > 0.0 && !spec.trigger_distance_m && yields(spec, st)) {
        step_back(spec, &st);
        continue;
      }
      double budget = spec.speed_mps * dt_s;
      while (budget > 0.0 && !st.done) {
        const Vec2 target = spec.waypoints[st.next_waypoint];
        const Vec2 delta = target - st.position;
        const double dist = norm(delta);
        if (dist > budget) {
          st.position = st.position + delta * (budget / dist);
          budget = 0.0;
        } else {
          st.position = target;
          budget -= dist;
          if (st.next_waypoint == 0 && spec.dwell_s > 0.0) {  // back at the start of a round
            st.dwell_until_s = t + spec.dwell_s;
            budget = 0.0;
          }
          ++st.next_waypoint;
          if (st.next_waypoint >= spec.waypoints.size()) {
            if (spec.loop && !spec.trigger_distance_m) {
              st.next_waypoint = 0;
            } else {
              st.done = true;
            }
          }
        }
      }
    }
  }

  /// A waiting person steps back, at half their walking speed, from a drone that comes
  /// within kStepBackClearM of them rather than stand in its way (the paper's crashes are
  /// almost all on reflective obstacles, none on people).
  void step_back(const Person& spec, PersonState* st) const {
    constexpr double kStepBackClearM = 0.6;
    for (const auto& d : drones) {
      if (!d->model.airborne()) continue;
      const Vec2 away =
          st->position - Vec2{d->model.truth().position.x, d->model.truth().position.y};
      const double dist = norm(away);
      if (dist > 1e-6 && dist < spec.radius_m + kStepBackClearM) {
        st->position = st->position + away * (0.5 * spec.speed_mps * dt_s / dist);
      }
    }
  }

  /// True when a flying drone is close in front of a walking person: they wait.
  bool yields(const Person& spec, const PersonState& st) const {
    const Vec2 heading = spec.waypoints[st.next_waypoint] - st.position;
    const double len = norm(heading);
    if (len < 1e-9) return false;
    for (const auto& d : drones) {
      if (!d->model.airborne()) continue;
      const Vec2 rel = Vec2{d->model.truth().position.x, d->model.truth().position.y} - st.position;
      const double dist = norm(rel);
      // Anywhere ahead of them (within 90 degrees of the walking direction): people look
      // where they walk, and hear a drone coming.
      if (dist < spec.yield_distance_m + spec.radius_m && dot(rel, heading) > 0.0) {
        return true;
      }
    }
    return false;
  }

  /// People and the other drones that a sensor on `self` could see: within range and inside
  /// a wedge of kViewHalfAngle about the heading (the 22.5 deg half field of view plus room
  /// for roll and pitch), so each ray tests only a few bodies.
  void bodies_near(int self, double range_m, std::vector<Body>* out) const {
    constexpr double kCosViewHalfAngle = 0.7071;  // 45 deg
    out->clear();
    const DroneTruth& me = drones[static_cast<std::size_t>(self)]->model.truth();
    const Vec2 p{me.position.x, me.position.y};
    // The sensor looks along the body heading turned by its mounting (a back sensor: 180 deg).
    const double sensor_yaw = me.yaw_rad + deg_to_rad(config.tof.mount_yaw_deg);
    const Vec2 heading{std::cos(sensor_yaw), std::sin(sensor_yaw)};
    auto visible = [&](Vec2 rel, double radius) {
      const double dist = norm(rel);
      if (dist > range_m + radius) return false;
      if (dist <= radius) return true;
      // Inside the wedge, or close enough to the wedge's edge that its radius reaches in.
      return dot(rel, heading) >= kCosViewHalfAngle * dist - radius;
    };
    for (std::size_t i = 0; i < people.size(); ++i) {
      const Person& spec = world.people[i];
      const Vec2 rel = people[i].position - p;
      if (!visible(rel, spec.radius_m)) continue;
      out->push_back({people[i].position, spec.radius_m, world.floor_z_m,
                      world.floor_z_m + spec.height_m, spec.material, TargetKind::kPerson,
                      static_cast<int>(i)});
    }
    const double r = config.drone.body_radius_m, hh = config.drone.body_half_height_m;
    for (std::size_t j = 0; j < drones.size(); ++j) {
      if (static_cast<int>(j) == self) continue;
      const DroneTruth& o = drones[j]->model.truth();
      const Vec2 rel = Vec2{o.position.x, o.position.y} - p;
      if (!visible(rel, r)) continue;
      out->push_back({{o.position.x, o.position.y},
                      r,
                      o.position.z - hh,
                      o.position.z + hh,
                      Material::kBlack,
                      TargetKind::kDrone,
                      static_cast<int>(j)});
    }
  }

  void crash(DroneRecord& d, CrashKind kind, std::string with, std::string cause) {
    d.model.crash();
    d.crash_kind = kind;
    d.crash_with = std::move(with);
    d.crash_cause = std::move(cause);
    d.crash_s = now_s();
    d.crash_position = {d.model.truth().position.x, d.model.truth().position.y};
    d.track.crash_position = d.crash_position;
    d.track.crash_cause = d.crash_cause;
  }

  void check_collisions() {
    const double r = config.drone.body_radius_m, hh = config.drone.body_half_height_m;
    // Static obstacles, ceiling and people.
    for (auto& dp : drones) {
      DroneRecord& d = *dp;
      if (!d.model.airborne()) continue;
      const DroneTruth& t = d.model.truth();
      const Vec2 p{t.position.x, t.position.y};
      const double z0 = t.position.z - hh, z1 = t.position.z + hh;
      const Clearance c = scene.clearance(p, r, z0, z1, kNearSearchM);
      if (c.obstacle >= 0) d.min_clearance_m = std::min(d.min_clearance_m, c.distance_m);
      if (c.obstacle >= 0 && c.distance_m <= 0.0) {
        const Obstacle& ob = world.obstacles[static_cast<std::size_t>(c.obstacle)];
        d.crash_material = ob.material;
        crash(d, CrashKind::kObstacle, ob.name,
              "obstacle " + quoted(ob.name) + " (" + std::string(to_string(ob.material)) + ")");
        continue;
      }
      if (world.ceiling_z_m && z1 >= *world.ceiling_z_m) {
        crash(d, CrashKind::kCeiling, "", "ceiling");
        continue;
      }
      for (std::size_t i = 0; i < people.size(); ++i) {
        const Person& spec = world.people[i];
        if (z0 > world.floor_z_m + spec.height_m) continue;
        const double gap = norm(people[i].position - p) - spec.radius_m - r;
        d.min_clearance_m = std::min(d.min_clearance_m, gap);
        if (gap <= 0.0) {
          crash(d, CrashKind::kPerson, spec.name, "person " + quoted(spec.name));
          break;
        }
      }
    }
    // Drone-drone: drones sorted by grid cell keep this linear in the number of drones.
    if (drones.size() < 2) return;
    cell_index.clear();
    auto cell_key = [](double x, double y) {
      const auto cx = static_cast<std::int64_t>(std::floor(x / kDroneHashCellM));
      const auto cy = static_cast<std::int64_t>(std::floor(y / kDroneHashCellM));
      return (static_cast<std::uint64_t>(cx + (1 << 30)) << 32) |
             static_cast<std::uint64_t>(cy + (1 << 30));
    };
    for (std::size_t i = 0; i < drones.size(); ++i) {
      const DroneTruth& t = drones[i]->model.truth();
      cell_index.push_back({cell_key(t.position.x, t.position.y), static_cast<int>(i)});
    }
    std::sort(cell_index.begin(), cell_index.end());
    for (std::size_t i = 0; i < drones.size(); ++i) {
      DroneRecord& a = *drones[i];
      const DroneTruth& ta = a.model.truth();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint64_t key =
              cell_key(ta.position.x + dx * kDroneHashCellM, ta.position.y + dy * kDroneHashCellM);
          auto it = std::lower_bound(cell_index.begin(), cell_index.end(),
                                     std::pair<std::uint64_t, int>{key, -1});
          for (; it != cell_index.end() && it->first == key; ++it) {
            const int j = it->second;
            if (j <= static_cast<int>(i)) continue;
            DroneRecord& b = *drones[static_cast<std::size_t>(j)];
            if (!a.model.airborne() && !b.model.airborne()) continue;
            const DroneTruth& tb = b.model.truth();
            if (std::abs(ta.position.z - tb.position.z) > 2.0 * hh) continue;
            const double gap =
                norm(Vec2{ta.position.x - tb.position.x, ta.position.y - tb.position.y}) - 2.0 * r;
            if (a.model.airborne()) a.min_clearance_m = std::min(a.min_clearance_m, gap);
            if (b.model.airborne()) b.min_clearance_m = std::min(b.min_clearance_m, gap);
            if (gap <= 0.0 && config.drone_collisions) {
              if (a.model.airborne()) {
                crash(a, CrashKind::kDrone, std::to_string(b.id), "drone " + std::to_string(b.id));
              }
              if (b.model.airborne()) {
                crash(b, CrashKind::kDrone, std::to_string(a.id), "drone " + std::to_string(a.id));
              }
            }
          }
        }
      }
    }
  }

  void sample(DroneRecord& d) {
    const DroneTruth& t = d.model.truth();
    const Vec2 p{t.position.x, t.position.y};
    const double speed = norm(t.velocity_mps);
    // A service run has no end: keep the recent track only (the older half goes at the cap).
    if (config.max_track_points > 0 && d.track.points.size() >= config.max_track_points) {
      const auto half = static_cast<std::ptrdiff_t>(d.track.points.size() / 2);
      d.track.points.erase(d.track.points.begin(), d.track.points.begin() + half);
    }
    d.track.points.push_back({now_s(), p, speed});
    for (const Region& region : world.regions) {
      if (std::find(d.regions.begin(), d.regions.end(), region.name) == d.regions.end() &&
          point_in_polygon(p, region.polygon)) {
        d.regions.push_back(region.name);
      }
    }
    if (!d.model.airborne()) return;
    const double hh = config.drone.body_half_height_m;
    const Clearance c = scene.clearance(p, config.drone.body_radius_m, t.position.z - hh,
                                        t.position.z + hh, kFarSearchM);
    if (c.obstacle >= 0) d.min_clearance_m = std::min(d.min_clearance_m, c.distance_m);
    if (speed > kBrakeFromMps && d.first_stop_s < 0.0) d.braked = true;
    if (d.braked && speed < kStoppedMps && d.first_stop_s < 0.0) d.first_stop_s = now_s();
    // The braking result: the closest distance ahead from the first stop until the drone has
    // settled (later hover drift is not braking).
    if (d.first_stop_s >= 0.0 && now_s() <= d.first_stop_s + kStopWindowS) {
      // Distance from the sensor to what is straight ahead at flight height.
      const Vec3 dir{std::cos(t.yaw_rad), std::sin(t.yaw_rad), 0.0};
      const double fwd = config.tof.mount_forward_m;
      const Vec3 origin{t.position.x + dir.x * fwd, t.position.y + dir.y * fwd, t.position.z};
      bodies_near(index_of(d), 4.0, &scratch_bodies);
      const RayHit hit = scene.cast(origin, dir, 4.0, scratch_bodies);
      if (hit.kind == TargetKind::kObstacle || hit.kind == TargetKind::kPerson ||
          hit.kind == TargetKind::kDrone) {
        d.stop_distance_m = std::min(d.stop_distance_m, hit.range_m);
      }
    }
  }

  int index_of(const DroneRecord& d) const { return id_to_index.at(d.id); }

  bool step() {
    if (finished) return false;
    const std::uint64_t tick = tick_count;
    const double now = now_s();
    move_people();
    collect_uplinks(tick);
    commands.clear();
    // Every tick, with or without news: a free-running transport can deliver commands that
    // arrived in between (a ground station's land or stop).
    if (controller) controller->exchange(now_ns(), uplinks, &commands);
    for (const idl::Command& cmd : commands) apply_command(cmd, now);
    for (auto& dp : drones) move_drone(*dp, now);
    check_collisions();
    ++tick_count;
    for (auto& dp : drones) {
      DroneRecord& d = *dp;
      if (tick % ticks_per_sample == 0 || (d.took_off && !d.down && !d.model.airborne())) sample(d);
      if (d.took_off && !d.down && !d.model.airborne()) {
        d.down = true;
        d.end_s = now_s();
      } else if (d.down && d.model.airborne()) {
        d.down = false;  // took off again (a service run): its flight goes on
        d.down_reported = false;
      }
    }
    // Over when every drone is down and has said so in a state (subscribers see it landed).
    bool all_down = config.end_when_all_down;
    for (const auto& dp : drones) all_down = all_down && dp->down && dp->down_reported;
    if (all_down || tick_count >= max_ticks) finished = true;
    return !finished;
  }

  /// The sensor and state schedules of this tick: what each drone sends the controller.
  void collect_uplinks(std::uint64_t tick) {
    uplinks.clear();
    for (std::size_t i = 0; i < drones.size(); ++i) {
      DroneRecord& d = *drones[i];
      const std::uint64_t phase =
          (tick + ticks_per_frame - d.frame_phase_ticks % ticks_per_frame) % ticks_per_frame;
      // Geometry is sampled `latency` before delivery: measure now, deliver later.
      const bool sensing = d.model.airborne() && d.model.phase() != DronePhase::kFalling;
      if (phase == (ticks_per_frame - latency_ticks) % ticks_per_frame && sensing) {
        const DroneTruth& t = d.model.truth();
        bodies_near(static_cast<int>(i), config.tof.max_range_m / 0.7, &scratch_bodies);
        d.tof_emulator.measure(scene, {t.position, t.yaw_rad, t.pitch_rad, t.roll_rad},
                               scratch_bodies, &d.frame);
        d.pending_frame = true;
      }
      DroneUplink up;
      up.drone_id = d.id;
      if (phase == 0 && d.pending_frame) {
        d.pending_frame = false;
        d.frame.drone_id = d.id;
        d.frame.sensor = std::abs(std::remainder(config.tof.mount_yaw_deg, 360.0)) > 90.0
                             ? idl::Sensor::kBack
                             : idl::Sensor::kFront;
        d.frame.seq = ++d.depth_seq;
        d.frame.drone_stamp_ns = now_ns();
        d.frame.host_stamp_ns = 0;
        up.depth = &d.frame;
        ++d.depth_frames;
      }
      if (tick % ticks_per_state == 0) {
        d.down_reported = d.down;
        d.model.fill_state(&d.state);
        d.state.drone_id = d.id;
        d.state.seq = ++d.state_seq;
        d.state.stamp_ns = now_ns();
        up.state = &d.state;
      }
      if (up.depth || up.state) uplinks.push_back(up);
    }
  }

  /// One command for one of our drones, and why it will land if it says land.
  void apply_command(const idl::Command& cmd, double now) {
    const auto it = id_to_index.find(cmd.drone_id);
    if (it == id_to_index.end()) return;  // not ours: ignored, like a radio would
    DroneRecord& d = *drones[static_cast<std::size_t>(it->second)];
    ++d.commands;
    const idl::CommandMode mode = cmd.mode;
    if (mode == idl::CommandMode::kVelocity && d.first_setpoint_s < 0.0) d.first_setpoint_s = now;
    if (mode == idl::CommandMode::kLand && d.model.airborne() &&
        d.model.phase() != DronePhase::kLanding && d.model.phase() != DronePhase::kFalling) {
      if (d.model.battery_v() < config.drone.low_voltage_v) {
        d.landing_reason = LandingReason::kBatteryLow;
      } else if (cmd.source_id == idl::command_source::kGround) {
        d.landing_reason = LandingReason::kGroundCommand;
      } else if (config.flight_time_s > 0.0 && d.first_setpoint_s >= 0.0 &&
                 now - d.first_setpoint_s >= config.flight_time_s - 0.5) {
        d.landing_reason = LandingReason::kFlightTimer;
      } else {
        d.landing_reason = LandingReason::kLandCommand;
      }
    }
    if (mode == idl::CommandMode::kEmergencyStop && d.model.airborne()) {
      d.landing_reason = LandingReason::kEmergencyStop;
    }
    // Only the ground may undo an emergency stop (docs/topics.md, command conventions), or the
    // emulated firmware itself after a plain stop setpoint (which cuts the motors unlatched;
    // the DDS transports never pass a source-2 command from outside).
    if (mode == idl::CommandMode::kResetEmergencyStop &&
        cmd.source_id != idl::command_source::kGround &&
        cmd.source_id != idl::command_source::kSimulator) {
      return;
    }
    d.model.apply(cmd, now);
  }

  /// One tick of a drone's flight, its distance metrics, and a touch-down: landed, or fallen.
  void move_drone(DroneRecord& d, double now) {
    const bool was_airborne = d.model.airborne();
    const DronePhase before = d.model.phase();
    bool near_wall = false;
    if (was_airborne) {
      const DroneTruth& t = d.model.truth();
      const Clearance c =
          scene.clearance({t.position.x, t.position.y}, config.drone.body_radius_m,
                          t.position.z - 1.0, t.position.z + 1.0, config.drone.near_wall_m);
      near_wall = c.obstacle >= 0 && c.distance_m < config.drone.near_wall_m;
    }
    d.model.step(dt_s, now + dt_s, near_wall);
    if (!d.took_off && d.model.airborne()) {
      d.took_off = true;
      d.takeoff_s = now;
    }
    if (was_airborne) {
      const DroneTruth& t = d.model.truth();
      const Vec2 p{t.position.x, t.position.y};
      d.distance_m += norm(p - d.last_position);
      const Vec2 est = d.model.estimated_position();
      d.distance_estimate_m += norm(est - d.last_estimate);
      d.max_speed_mps = std::max(d.max_speed_mps, norm(t.velocity_mps));
      if (t.flow_saturated) d.flow_lost_s += dt_s;
      d.max_tilt_rad = std::max(d.max_tilt_rad, norm(t.tilt_rad));
    }
    d.last_position = {d.model.truth().position.x, d.model.truth().position.y};
    d.last_estimate = d.model.estimated_position();
    if (before != DronePhase::kLanded && d.model.phase() == DronePhase::kLanded && d.took_off) {
      const double fall_m = d.model.fall_height_m();
      const bool watchdog = d.model.landing_cause() == LandingCause::kWatchdog;
      if (watchdog && fall_m > kSafeDropM) {
        // The motors stopped in the air: the drone fell, it did not land.
        char cause[96];
        std::snprintf(cause, sizeof cause,
                      "fall: the commander watchdog stopped the motors %.2f m up", fall_m);
        crash(d, CrashKind::kFall, "", cause);
        return;
      }
      if (watchdog) d.landing_reason = LandingReason::kWatchdog;
      if (d.landing_reason == LandingReason::kNone) d.landing_reason = LandingReason::kLandCommand;
      d.track.land_position = d.last_position;
    }
  }

  const World& world;
  SimConfig config;
  Controller* controller;
  Scene scene;
  std::vector<std::unique_ptr<DroneRecord>> drones;
  std::unordered_map<std::uint16_t, int> id_to_index;
  std::vector<PersonState> people;
  std::uint64_t ticks_per_frame = 20, ticks_per_state = 3, ticks_per_sample = 15, latency_ticks = 0;
  std::uint64_t max_ticks = 0;
  std::uint64_t tick_count = 0;
  double dt_s = 1.0 / 300.0;
  bool finished = false;
  std::vector<DroneUplink> uplinks;
  std::vector<idl::Command> commands;
  std::vector<Body> scratch_bodies;
  std::vector<std::pair<std::uint64_t, int>> cell_index;  // (grid cell, drone), sorted
};

Simulation::Simulation(const World& world, const SimConfig& config, Controller* controller)
    : impl_(std::make_unique<Impl>(world, config, controller)) {}
Simulation::~Simulation() = default;

bool Simulation::step() { return impl_->step(); }

void Simulation::run(const std::function<void(double)>& progress) {
  const auto ticks_per_second = static_cast<std::uint64_t>(std::llround(impl_->config.tick_hz));
  while (impl_->step()) {
    if (progress && impl_->tick_count % ticks_per_second == 0) progress(impl_->now_s());
  }
  if (progress) progress(impl_->now_s());
}

std::uint64_t Simulation::tick() const noexcept { return impl_->tick_count; }
double Simulation::time_s() const noexcept { return impl_->now_s(); }
std::uint64_t Simulation::time_ns() const noexcept { return impl_->now_ns(); }
bool Simulation::finished() const noexcept { return impl_->finished; }
int Simulation::drone_count() const noexcept { return static_cast<int>(impl_->drones.size()); }
const DroneModel& Simulation::drone(int index) const {
  return impl_->drones.at(static_cast<std::size_t>(index))->model;
}
const Scene& Simulation::scene() const noexcept { return impl_->scene; }

std::vector<Vec2> Simulation::person_positions() const {
  std::vector<Vec2> out;
  for (const auto& p : impl_->people) out.push_back(p.position);
  return out;
}

std::string_view to_string(CrashKind k) noexcept {
  switch (k) {
    case CrashKind::kNone: return "";
    case CrashKind::kObstacle: return "obstacle";
    case CrashKind::kCeiling: return "ceiling";
    case CrashKind::kPerson: return "person";
    case CrashKind::kDrone: return "drone";
    case CrashKind::kFall: return "fall";
  }
  return "?";
}

std::string_view to_string(LandingReason r) noexcept {
  switch (r) {
    case LandingReason::kNone: return "";
    case LandingReason::kLandCommand: return "land_command";
    case LandingReason::kGroundCommand: return "ground_command";
    case LandingReason::kFlightTimer: return "flight_timer";
    case LandingReason::kBatteryLow: return "battery_low";
    case LandingReason::kEmergencyStop: return "emergency_stop";
    case LandingReason::kWatchdog: return "watchdog";
  }
  return "?";
}

std::string crash_label(const FlightSummary& s) {
  if (s.crash_kind == CrashKind::kObstacle) return std::string(to_string(s.crash_material));
  return std::string(to_string(s.crash_kind));
}

std::vector<FlightSummary> Simulation::summaries() const {
  std::vector<FlightSummary> out;
  for (const auto& dp : impl_->drones) {
    const DroneRecord& d = *dp;
    FlightSummary s;
    s.drone_id = d.id;
    s.crashed = d.model.phase() == DronePhase::kCrashed;
    s.crash_kind = d.crash_kind;
    s.crash_material = d.crash_material;
    s.crash_with = d.crash_with;
    s.crash_cause = d.crash_cause;
    s.crash_time_s = d.crash_s;
    s.crash_position = d.crash_position;
    s.landing_reason = s.crashed ? LandingReason::kNone : d.landing_reason;
    s.airborne_at_end = d.model.airborne();
    const double end = d.down ? d.end_s : impl_->now_s();
    s.flight_time_s = d.took_off ? end - d.takeoff_s : 0.0;
    s.distance_m = d.distance_m;
    s.distance_estimate_m = d.distance_estimate_m;
    s.mean_speed_mps = s.flight_time_s > 0.0 ? d.distance_m / s.flight_time_s : 0.0;
    s.max_speed_mps = d.max_speed_mps;
    s.flow_lost_s = d.flow_lost_s;
    s.max_tilt_deg = rad_to_deg(d.max_tilt_rad);
    s.min_clearance_m = std::isfinite(d.min_clearance_m) ? d.min_clearance_m : kFarSearchM;
    if (std::isfinite(d.stop_distance_m)) s.stop_distance_m = d.stop_distance_m;
    s.regions_reached = d.regions;
    s.depth_frames = d.depth_frames;
    s.commands = d.commands;
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<PlotTrack> Simulation::tracks() const {
  std::vector<PlotTrack> out;
  for (const auto& dp : impl_->drones) out.push_back(dp->track);
  return out;
}

}  // namespace tofpilot::sim
