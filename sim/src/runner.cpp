// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "tofpilot/sim/paper_controller.hpp"

namespace tofpilot::sim {

PaperControllerConfig make_controller_config(const World& world, const RunOptions& options) {
  PaperControllerConfig c;
  c.params.max_vx_mps = static_cast<float>(options.vmax_mps.value_or(world.run.vmax_mps));
  c.params.default_height_m =
      static_cast<float>(options.cruise_height_m.value_or(world.run.cruise_height_m));
  c.steering = options.steering.value_or(world.run.steering);
  c.flight_time_s = options.duration_s.value_or(world.run.duration_s);
  c.swarm_guard = options.swarm_guard;
  // The core's accel limits and relax steps are per nominal frame period.
  c.params.frame_period_s = static_cast<float>(1.0 / options.tof_rate_hz);
  return c;
}

SimConfig make_sim_config(const World& world, const RunOptions& options) {
  SimConfig config;
  config.drones = options.drones;
  config.seed = options.seed;
  config.flight_time_s = options.duration_s.value_or(world.run.duration_s);
  config.max_time_s = config.flight_time_s + options.landing_margin_s;
  config.spawn_offset = options.spawn_offset;
  config.spawn_jitter_m = world.run.spawn_jitter_m;
  config.spawn_yaw_jitter_deg = world.run.spawn_yaw_jitter_deg;
  config.drone.absolute_positioning =
      options.absolute_positioning.value_or(world.run.absolute_positioning);
  if (config.drone.absolute_positioning) {
    // The estimator fuses the absolute positions too, which keeps its velocity honest: a
    // quarter of the flow deck's hover drift and braking error.
    config.drone.drift_sigma_mps *= 0.25;
    config.drone.brake_error_gain *= 0.25;
  }
  config.tof.realistic = options.realistic_sensor;
  config.tof.zones_per_side = options.tof_zones_per_side;
  config.tof.rate_hz = options.tof_rate_hz;
  // The sensor's latency budget is part of its period: keep it within a faster period.
  config.tof.latency_s = std::min(config.tof.latency_s, 0.75 / options.tof_rate_hz);
  return config;
}

RunResult run_paper_flight(const World& world, const RunOptions& options,
                           const std::function<void(double, double)>& progress) {
  const SimConfig config = make_sim_config(world, options);
  PaperController controller(make_controller_config(world, options));
  Simulation sim(world, config, &controller);
  const auto start = std::chrono::steady_clock::now();
  sim.run([&](double t) {
    if (progress) progress(t, config.max_time_s);
  });
  RunResult result;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.sim_time_s = sim.time_s();
  result.summaries = sim.summaries();
  result.tracks = sim.tracks();
  return result;
}

std::vector<SweepRow> run_sweep(const World& world, const SweepOptions& options,
                                const std::function<void(int, int)>& progress) {
  const int per_speed = std::max(0, options.flights);
  const int total = per_speed * static_cast<int>(options.vmax_mps.size());
  std::vector<FlightSummary> results(static_cast<std::size_t>(total));
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;  // the first flight that threw; the others stop taking jobs
  std::mutex failure_mutex;
  auto worker = [&] {
    for (int job = next++; job < total; job = next++) {
      try {
        const int speed = job / per_speed, flight = job % per_speed;
        RunOptions run;
        run.vmax_mps = options.vmax_mps[static_cast<std::size_t>(speed)];
        run.duration_s = options.duration_s;
        run.seed = options.base_seed + static_cast<std::uint64_t>(flight);
        run.spawn_offset = flight;
        run.realistic_sensor = options.realistic_sensor;
        results[static_cast<std::size_t>(job)] = run_paper_flight(world, run).summaries.front();
        const int finished = ++done;
        if (progress) {
          const std::lock_guard lock(progress_mutex);
          progress(finished, total);
        }
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = total;  // no more jobs
      }
    }
  };
  std::vector<std::thread> threads;
  const int jobs = std::clamp(options.jobs, 1, std::max(1, total));
  for (int i = 1; i < jobs; ++i) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<SweepRow> rows;
  for (std::size_t s = 0; s < options.vmax_mps.size(); ++s) {
    SweepRow row;
    row.vmax_mps = options.vmax_mps[s];
    row.flights = per_speed;
    double time_all = 0.0, dist_all = 0.0, time_ok = 0.0, dist_ok = 0.0;
    int crashes = 0;
    for (int f = 0; f < per_speed; ++f) {
      const FlightSummary& r =
          results[s * static_cast<std::size_t>(per_speed) + static_cast<std::size_t>(f)];
      time_all += r.flight_time_s;
      dist_all += r.distance_m;
      if (r.crashed) {
        ++crashes;
        row.crash_causes.push_back(crash_label(r));
      } else {
        ++row.crash_free;
        time_ok += r.flight_time_s;
        dist_ok += r.distance_m;
      }
    }
    if (per_speed > 0) {
      row.crash_free_rate = static_cast<double>(row.crash_free) / per_speed;
      row.mean_flight_time_s = time_all / per_speed;
      row.mean_distance_m = dist_all / per_speed;
    }
    row.crashes = crashes;
    row.mean_time_until_crash_s = time_all / std::max(1, crashes);
    row.mean_distance_until_crash_m = dist_all / std::max(1, crashes);
    if (row.crash_free > 0) {
      row.mean_flight_time_ok_s = time_ok / row.crash_free;
      row.mean_distance_ok_m = dist_ok / row.crash_free;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace tofpilot::sim
