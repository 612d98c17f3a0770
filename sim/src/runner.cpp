// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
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
  c.policy = options.policy;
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
    // quarter of the flow deck's hover drift, braking error and missed flow.
    config.drone.drift_sigma_mps *= 0.25;
    config.drone.brake_error_gain *= 0.25;
    config.drone.flow_error_share *= 0.25;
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

std::vector<SweepFlight> run_sweep_flights(const World& world, const SweepOptions& options,
                                           const std::function<void(int, int)>& progress) {
  const int per_speed = std::max(0, options.flights);
  const int count = std::max(1, options.shard_count);
  std::vector<int> owned;  // the shard's flights, in sweep order
  for (int j = options.shard_index; j < per_speed * static_cast<int>(options.vmax_mps.size());
       j += count) {
    owned.push_back(j);
  }
  const int total = static_cast<int>(owned.size());
  std::vector<SweepFlight> results(owned.size());
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;  // the first flight that threw; the others stop taking jobs
  std::mutex failure_mutex;
  auto worker = [&] {
    for (int job = next++; job < total; job = next++) {
      try {
        const int j = owned[static_cast<std::size_t>(job)];
        SweepFlight& out = results[static_cast<std::size_t>(job)];
        out.speed_index = j / per_speed;
        out.flight = j % per_speed;
        RunOptions run;
        run.vmax_mps = options.vmax_mps[static_cast<std::size_t>(out.speed_index)];
        run.duration_s = options.duration_s;
        run.seed = options.base_seed + static_cast<std::uint64_t>(out.flight);
        run.spawn_offset = out.flight;
        run.realistic_sensor = options.realistic_sensor;
        run.policy = options.policy;
        const FlightSummary r = run_paper_flight(world, run).summaries.front();
        out.crashed = r.crashed;
        out.crash_label = r.crashed ? crash_label(r) : "";
        out.flight_time_s = r.flight_time_s;
        out.distance_m = r.distance_m;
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
  return results;
}

namespace {

SweepRow summarise_speed(double vmax_mps, std::span<const SweepFlight> flights) {
  SweepRow row;
  row.vmax_mps = vmax_mps;
  row.flights = static_cast<int>(flights.size());
  double time_all = 0.0, dist_all = 0.0, time_ok = 0.0, dist_ok = 0.0;
  for (const SweepFlight& r : flights) {
    time_all += r.flight_time_s;
    dist_all += r.distance_m;
    if (r.crashed) {
      ++row.crashes;
      row.crash_causes.push_back(r.crash_label);
    } else {
      ++row.crash_free;
      time_ok += r.flight_time_s;
      dist_ok += r.distance_m;
    }
  }
  if (row.flights > 0) {
    row.crash_free_rate = static_cast<double>(row.crash_free) / row.flights;
    row.mean_flight_time_s = time_all / row.flights;
    row.mean_distance_m = dist_all / row.flights;
  }
  row.mean_time_until_crash_s = time_all / std::max(1, row.crashes);
  row.mean_distance_until_crash_m = dist_all / std::max(1, row.crashes);
  if (row.crash_free > 0) {
    row.mean_flight_time_ok_s = time_ok / row.crash_free;
    row.mean_distance_ok_m = dist_ok / row.crash_free;
  }
  return row;
}

}  // namespace

std::vector<SweepRow> summarise_sweep(const SweepOptions& options,
                                      const std::vector<SweepFlight>& flights) {
  const int per_speed = std::max(0, options.flights);
  const int speeds = static_cast<int>(options.vmax_mps.size());
  auto name = [](int speed_index, int flight) {
    return "speed " + std::to_string(speed_index) + " flight " + std::to_string(flight);
  };
  // Each flight into its place in sweep order, so that the sums (and so the means, to the
  // last bit) are the unsharded ones.
  std::vector<SweepFlight> in_order(static_cast<std::size_t>(per_speed * speeds));
  std::vector<bool> placed(in_order.size(), false);
  for (const SweepFlight& f : flights) {
    if (f.speed_index < 0 || f.speed_index >= speeds || f.flight < 0 || f.flight >= per_speed) {
      throw std::invalid_argument(name(f.speed_index, f.flight) + ": not a flight of this sweep (" +
                                  std::to_string(speeds) + " speeds x " +
                                  std::to_string(per_speed) + " flights)");
    }
    const auto j = static_cast<std::size_t>(f.speed_index * per_speed + f.flight);
    if (placed[j]) throw std::invalid_argument(name(f.speed_index, f.flight) + ": appears twice");
    placed[j] = true;
    in_order[j] = f;
  }
  for (std::size_t j = 0; j < placed.size(); ++j) {
    if (!placed[j]) {
      const int i = static_cast<int>(j);
      throw std::invalid_argument(name(i / per_speed, i % per_speed) + ": missing");
    }
  }
  std::vector<SweepRow> rows;
  for (int s = 0; s < speeds; ++s) {
    const std::span<const SweepFlight> of_speed(
        in_order.data() + static_cast<std::ptrdiff_t>(s) * per_speed,
        static_cast<std::size_t>(per_speed));
    rows.push_back(summarise_speed(options.vmax_mps[static_cast<std::size_t>(s)], of_speed));
  }
  return rows;
}

std::vector<SweepRow> run_sweep(const World& world, const SweepOptions& options,
                                const std::function<void(int, int)>& progress) {
  SweepOptions all = options;
  all.shard_index = 0;
  all.shard_count = 1;
  return summarise_sweep(all, run_sweep_flights(world, all, progress));
}

}  // namespace tofpilot::sim
