// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim run|sweep|bench|worlds`.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"
#include "tofpilot/sim/commands.hpp"
#include "tofpilot/sim/paper_controller.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/transport/crtp_udp.hpp"
#include "tofpilot/sim/transport/dds_lockstep.hpp"
#include "tofpilot/sim/transport/dds_paced.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim::cli {
namespace {

using host::kExitRuntime;
using host::kExitUsage;

using host::fixed;

/// A one-line progress bar on stderr, redrawn at most ten times a second, only on a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO) != 0) {}
  ~ProgressBar() { finish(); }
  void update(double done, double total, const std::string& label) {
    if (!enabled_ || total <= 0.0) return;
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_ < std::chrono::milliseconds(100) && done < total) return;
    last_ = now;
    drawn_ = true;
    constexpr int kWidth = 30;
    const double f = std::clamp(done / total, 0.0, 1.0);
    const int filled = static_cast<int>(f * kWidth);
    std::fprintf(stderr, "\r[%s%s] %3d%% %s",
                 std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(),
                 static_cast<int>(f * 100.0), label.c_str());
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_ && drawn_) std::fprintf(stderr, "\r\033[K");
    drawn_ = false;
  }

 private:
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

nlohmann::json summary_json(const FlightSummary& s, const std::string& world, std::uint64_t seed,
                            double vmax) {
  nlohmann::json j;
  j["drone_id"] = s.drone_id;
  j["world"] = world;
  j["seed"] = seed;
  j["vmax_mps"] = vmax;
  j["crashed"] = s.crashed;
  j["crash_cause"] = s.crash_cause;
  j["crash_kind"] = s.crash_kind;
  j["crash_time_s"] = s.crashed ? nlohmann::json(s.crash_time_s) : nlohmann::json(nullptr);
  j["crash_position_m"] = s.crashed
                              ? nlohmann::json::array({s.crash_position.x, s.crash_position.y})
                              : nlohmann::json(nullptr);
  j["landing_reason"] = s.landing_reason;
  j["airborne_at_end"] = s.airborne_at_end;
  j["flight_time_s"] = s.flight_time_s;
  j["distance_m"] = s.distance_m;
  j["distance_estimate_m"] = s.distance_estimate_m;
  j["mean_speed_mps"] = s.mean_speed_mps;
  j["max_speed_mps"] = s.max_speed_mps;
  j["min_clearance_m"] = s.min_clearance_m;
  j["stop_distance_m"] =
      s.stop_distance_m ? nlohmann::json(*s.stop_distance_m) : nlohmann::json(nullptr);
  j["regions_reached"] = s.regions_reached;
  j["depth_frames"] = s.depth_frames;
  j["commands"] = s.commands;
  return j;
}

std::string describe(const FlightSummary& s) {
  std::ostringstream out;
  out << "drone " << s.drone_id << ": ";
  if (s.crashed) {
    out << "CRASHED at " << fixed(s.crash_time_s, 1) << " s at (" << fixed(s.crash_position.x, 2)
        << ", " << fixed(s.crash_position.y, 2) << ") into " << s.crash_cause;
  } else if (s.airborne_at_end) {
    out << "still flying when the run ended";
  } else if (s.flight_time_s > 0.0) {
    out << "landed (" << s.landing_reason << ")";
  } else {
    out << "never took off";
  }
  out << "; flight " << fixed(s.flight_time_s, 1) << " s, " << fixed(s.distance_m, 1) << " m, mean "
      << fixed(s.mean_speed_mps, 2) << " m/s (max " << fixed(s.max_speed_mps, 2)
      << "), closest approach " << fixed(s.min_clearance_m, 2) << " m";
  if (s.stop_distance_m)
    out << ", stopped " << fixed(*s.stop_distance_m, 2) << " m before the obstacle";
  if (!s.regions_reached.empty()) {
    out << ", reached";
    for (const auto& r : s.regions_reached) out << ' ' << r;
  }
  return out.str();
}

bool write_file(const std::string& path, const std::string& text, std::ostream& err) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) {
    err << "error: cannot write " << path << "\n";
    return false;
  }
  return true;
}

/// Configuration errors name the engine's field ("tof.rate_hz: ..."); say which option set it.
std::string option_error(const std::string& message) {
  static const std::pair<const char*, const char*> kOptions[] = {
      {"drones:", "--drones"},
      {"tof.rate_hz:", "--tof-hz"},
      {"tof.zones_per_side:", "--zones"},
      {"tof.latency_s:", "--tof-hz"},
      {"max_time_s:", "--duration"},
  };
  for (const auto& [field, option] : kOptions) {
    if (message.rfind(field, 0) == 0) return std::string(option) + ": " + message;
  }
  return message;
}

/// Loads a world; on failure prints "error: <file>:<line>: <field>: <problem>".
bool load_or_report(const std::string& name_or_path, World* out) {
  try {
    *out = load_world(name_or_path);
    return true;
  } catch (const WorldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
}

struct RunArgs {
  std::string world;
  double vmax = NAN;
  std::uint64_t seed = 7;
  int drones = 1;
  double duration = NAN;
  double cruise_height = NAN;
  std::string steering = "world";
  std::string positioning = "world";
  std::string swarm_guard = "on";
  std::string plot;
  std::string colour_by = "speed";
  bool json = false;
  bool ideal_sensor = false;
  int zones = 8;
  double tof_hz = NAN;
};

int run_run(const RunArgs& a) {
  World world;
  if (!load_or_report(a.world, &world)) return kExitUsage;
  RunOptions options;
  if (!std::isnan(a.vmax)) options.vmax_mps = a.vmax;
  if (!std::isnan(a.duration)) options.duration_s = a.duration;
  if (!std::isnan(a.cruise_height)) options.cruise_height_m = a.cruise_height;
  if (a.steering != "world") options.steering = a.steering == "on";
  if (a.positioning != "world") options.absolute_positioning = a.positioning == "absolute";
  options.swarm_guard = a.swarm_guard == "on";
  options.seed = a.seed;
  options.drones = a.drones;
  options.realistic_sensor = !a.ideal_sensor;
  options.tof_zones_per_side = a.zones;
  options.tof_rate_hz = std::isnan(a.tof_hz) ? (a.zones == 4 ? 60.0 : 15.0) : a.tof_hz;
  RunResult result;
  try {
    ProgressBar bar(!a.json);
    result = run_paper_flight(world, options, [&](double t, double total) {
      bar.update(t, total, fixed(t, 0) + " / " + fixed(total, 0) + " s simulated");
    });
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << option_error(e.what()) << "\n";
    return kExitUsage;
  }
  const double vmax = options.vmax_mps.value_or(world.run.vmax_mps);
  if (a.json) {
    for (const auto& s : result.summaries)
      std::cout << summary_json(s, world.name, a.seed, vmax).dump() << "\n";
  } else {
    std::cout << "world " << world.name << ": " << result.summaries.size() << " drone(s), vmax "
              << fixed(vmax, 2) << " m/s, seed " << a.seed << "; " << fixed(result.sim_time_s, 1)
              << " s simulated in " << fixed(result.wall_time_s, 2) << " s ("
              << fixed(result.sim_time_s / std::max(result.wall_time_s, 1e-9), 0)
              << "x real time)\n";
    for (const auto& s : result.summaries) std::cout << describe(s) << "\n";
  }
  if (!a.plot.empty()) {
    TrajectoryPlotOptions po;
    po.colour_by = a.colour_by == "time" ? TrajectoryPlotOptions::ColourBy::kTime
                                         : TrajectoryPlotOptions::ColourBy::kSpeed;
    po.title = world.name + ": vmax " + fixed(vmax, 1) + " m/s, seed " + std::to_string(a.seed);
    if (!write_file(a.plot, render_trajectory_svg(world, result.tracks, po), std::cerr)) {
      return kExitRuntime;
    }
    if (!a.json) std::cout << "plot written to " << a.plot << "\n";
  }
  return 0;
}

struct SweepArgs {
  std::string world;
  std::string vmax_list = "0.5,1,1.5,2";
  int flights = 20;
  int jobs = 1;
  std::uint64_t seed = 7;
  double duration = NAN;
  std::string format = "table";
  bool json = false;
  std::string plot;
};

bool parse_speeds(const std::string& text, std::vector<double>* out, std::string* bad) {
  // Every comma separates two speeds: "1,2," and ",1" have an empty item.
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    // The same range as `sim run --vmax`.
    if (item.empty() || end == item.c_str() || *end != '\0' || !(v >= 0.05) || v > 5.0) {
      *bad = item;
      return false;
    }
    out->push_back(v);
    if (comma == std::string::npos) return true;
    start = comma + 1;
  }
}

int run_sweep_command(const SweepArgs& a) {
  World world;
  if (!load_or_report(a.world, &world)) return kExitUsage;
  SweepOptions options;
  options.vmax_mps.clear();
  std::string bad;
  if (!parse_speeds(a.vmax_list, &options.vmax_mps, &bad)) {
    std::cerr << "error: --vmax: '" << bad
              << "' is not a speed in m/s between 0.05 and 5 (expected a comma-separated list "
                 "such as 0.5,1,1.5,2)\n";
    return kExitUsage;
  }
  options.flights = a.flights;
  options.jobs = a.jobs;
  options.base_seed = a.seed;
  if (!std::isnan(a.duration)) options.duration_s = a.duration;
  const bool json = a.json || a.format == "json";
  std::vector<SweepRow> rows;
  try {
    ProgressBar bar(!json);
    rows = run_sweep(world, options, [&](int done, int total) {
      bar.update(done, total, std::to_string(done) + " / " + std::to_string(total) + " flights");
    });
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << option_error(e.what()) << "\n";
    return kExitUsage;
  }
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) {
      std::map<std::string, int> causes;
      for (const auto& c : r.crash_causes) ++causes[c];
      out.push_back({{"world", world.name},
                     {"vmax_mps", r.vmax_mps},
                     {"flights", r.flights},
                     {"crash_free", r.crash_free},
                     {"crashes", r.crashes},
                     {"crash_free_rate", r.crash_free_rate},
                     {"mean_flight_time_s", r.mean_flight_time_s},
                     {"mean_distance_m", r.mean_distance_m},
                     {"mean_time_until_crash_s", r.mean_time_until_crash_s},
                     {"mean_distance_until_crash_m", r.mean_distance_until_crash_m},
                     // No crash: the until-crash figures are the totals, a lower bound.
                     {"until_crash_lower_bound", r.crashes == 0},
                     {"mean_flight_time_ok_s", r.mean_flight_time_ok_s},
                     {"mean_distance_ok_m", r.mean_distance_ok_m},
                     {"crash_causes", causes}});
    }
    std::cout << out.dump(2) << "\n";
  } else if (a.format == "csv") {
    std::cout << "world,vmax_mps,flights,crash_free,crashes,crash_free_rate,mean_flight_time_s,"
                 "mean_distance_m,mean_time_until_crash_s,mean_distance_until_crash_m,"
                 "until_crash_lower_bound,mean_flight_time_ok_s,mean_distance_ok_m\n";
    for (const auto& r : rows) {
      std::cout << world.name << ',' << r.vmax_mps << ',' << r.flights << ',' << r.crash_free << ','
                << r.crashes << ',' << fixed(r.crash_free_rate, 3) << ','
                << fixed(r.mean_flight_time_s, 1) << ',' << fixed(r.mean_distance_m, 1) << ','
                << fixed(r.mean_time_until_crash_s, 1) << ','
                << fixed(r.mean_distance_until_crash_m, 1) << ','
                << (r.crashes == 0 ? "true" : "false") << ',' << fixed(r.mean_flight_time_ok_s, 1)
                << ',' << fixed(r.mean_distance_ok_m, 1) << "\n";
    }
  } else {
    std::printf("%-8s %7s %10s %10s %10s %12s %12s  %s\n", "vmax", "flights", "crash-free",
                "time [s]", "dist [m]", "t/crash [s]", "d/crash [m]", "crash causes");
    for (const auto& r : rows) {
      std::map<std::string, int> causes;
      for (const auto& c : r.crash_causes) ++causes[c];
      std::string cause_text;
      for (const auto& [k, n] : causes)
        cause_text += (cause_text.empty() ? "" : ", ") + k + " " + std::to_string(n);
      // No crash: the until-crash columns are totals, a lower bound (">").
      const std::string bound = r.crashes == 0 ? ">" : "";
      std::printf("%-8s %7d %9.0f%% %10.1f %10.1f %12s %12s  %s\n",
                  (fixed(r.vmax_mps, 1) + " m/s").c_str(), r.flights, 100.0 * r.crash_free_rate,
                  r.mean_flight_time_s, r.mean_distance_m,
                  (bound + fixed(r.mean_time_until_crash_s, 1)).c_str(),
                  (bound + fixed(r.mean_distance_until_crash_m, 1)).c_str(),
                  cause_text.empty() ? "-" : cause_text.c_str());
    }
  }
  if (!a.plot.empty() && !write_file(a.plot, render_sweep_svg(world.name, rows), std::cerr)) {
    return kExitRuntime;
  }
  return 0;
}

struct ServeArgs {
  std::string world;
  int drones = 1;
  std::uint64_t seed = 7;
  double duration = NAN;
  dds::DdsCliOptions dds;
  bool no_takeoff = false;
  double wait_peer_s = 10.0;
  std::uint32_t wait_readers = 1;
  bool json = false;
  std::string plot;
  bool realtime = false;
  double rate = 0.0;  // 0: lockstep
  double hold_after_s = 0.3;
  double land_after_s = 5.0;
  std::string positioning = "world";
  double linger_s = 0.0;
  bool hold_after_given = false;
  bool land_after_given = false;
  int crtp_udp_port = 0;  // 0: the drones speak DDS
};

std::atomic<bool>& g_serve_stop = host::stop_flag();  // SIGINT, SIGTERM

/// Stays in the domain a while after the run, so that a late joiner (a ground station) still
/// gets the final states and clock (transient-local). Ctrl-C cuts it short.
void linger(double seconds) {
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(seconds));
  while (!g_serve_stop && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// Publishes truth at 20 Hz and the clock at 10 Hz of simulated time.
class SimTopicSchedule {
 public:
  SimTopicSchedule(SimTopicWriters* writers, idl::ClockPacing pacing, double rate)
      : writers_(writers), pacing_(pacing), rate_(rate) {}
  void after_step(const Simulation& sim, std::uint16_t first_id) {
    const std::uint64_t t = sim.time_ns();
    if (t >= next_truth_ns_) {
      writers_->publish_truth(sim, first_id);
      next_truth_ns_ = t + 50'000'000;
    }
    if (t >= next_clock_ns_) {
      writers_->publish_clock(sim, pacing_, rate_);
      next_clock_ns_ = t + 100'000'000;
    }
  }
  void finish(const Simulation& sim, std::uint16_t first_id) {
    writers_->publish_truth(sim, first_id);
    writers_->publish_clock(sim, idl::ClockPacing::kFinished, rate_);
  }

 private:
  SimTopicWriters* writers_;
  idl::ClockPacing pacing_;
  double rate_;
  std::uint64_t next_truth_ns_ = 0;
  std::uint64_t next_clock_ns_ = 0;
};

/// The end of a run in either mode: the final truth and `finished` clock, everything
/// acknowledged by the readers, then the linger for late joiners.
template <typename Link>
void end_run(const Simulation& sim, std::uint16_t first_id, SimTopicSchedule* schedule, Link* link,
             SimTopicWriters* topics, double linger_s) {
  schedule->finish(sim, first_id);
  link->flush(std::chrono::milliseconds(1000));
  topics->flush(std::chrono::milliseconds(1000));
  linger(linger_s);
}

int report_serve(const ServeArgs& a, const World& world, const Simulation& sim,
                 const std::string& link_text) {
  if (a.json) {
    for (const auto& s : sim.summaries()) {
      std::cout << summary_json(s, world.name, a.seed, world.run.vmax_mps).dump() << "\n";
    }
  } else {
    std::cout << "world " << world.name << ": " << sim.drone_count() << " drone(s) over DDS "
              << link_text << ", seed " << a.seed << "; " << fixed(sim.time_s(), 1)
              << " s simulated" << (g_serve_stop ? " (stopped)" : "") << "\n";
    for (const auto& s : sim.summaries()) std::cout << describe(s) << "\n";
  }
  if (!a.plot.empty()) {
    TrajectoryPlotOptions po;
    po.title = world.name + " over DDS, seed " + std::to_string(a.seed);
    if (!write_file(a.plot, render_trajectory_svg(world, sim.tracks(), po), std::cerr)) {
      return kExitRuntime;
    }
  }
  return 0;
}

/// Steps `sim` paced at `rate` x real time until it ends or Ctrl-C, printing `link`'s events.
template <typename Link>
void run_paced(Simulation& sim, Link* link, SimTopicSchedule* schedule, std::uint16_t first_id,
               double rate, bool quiet) {
  using SteadyClock = std::chrono::steady_clock;
  const auto start = SteadyClock::now();
  double next_progress_s = 0.0;
  while (!g_serve_stop && sim.step()) {
    schedule->after_step(sim, first_id);
    if constexpr (requires { link->take_events(); }) {
      for (const auto& e : link->take_events()) {
        std::cerr << "t=" << fixed(sim.time_s(), 2) << " s: " << e << "\n";
      }
    }
    if (!quiet && sim.time_s() >= next_progress_s) {
      std::cerr << "t=" << fixed(sim.time_s(), 0) << " s simulated\n";
      next_progress_s += 10.0;
    }
    // Sleep until the wall clock catches up with rate x simulated time.
    const auto due = start + std::chrono::duration_cast<SteadyClock::duration>(
                                 std::chrono::duration<double>(sim.time_s() / rate));
    if (due > SteadyClock::now()) std::this_thread::sleep_until(due);
  }
}

/// --crtp-udp: the drones are emulated Crazyflies on UDP; truth and clock still go to DDS.
int run_serve_crtp(const ServeArgs& a, const World& world, const SimConfig& config,
                   const dds::ParticipantConfig& dds_config, double rate) {
  CrtpUdpOptions o;
  o.base_port = static_cast<std::uint16_t>(a.crtp_udp_port);
  o.first_drone_id = config.first_drone_id;
  o.drones = a.drones;
  o.takeoff = !a.no_takeoff;
  o.takeoff_height_m = static_cast<float>(world.run.cruise_height_m);
  auto participant = dds::Participant::create(dds_config);
  int rc = 0;
  {
    CrtpUdpController link(o);
    SimTopicWriters topics(*participant);
    std::cerr << "tofpilot sim serve: " << world.name << ", " << a.drones
              << " emulated Crazyflie(s) on udp://127.0.0.1:" << a.crtp_udp_port;
    if (a.drones > 1) std::cerr << "-" << a.crtp_udp_port + a.drones - 1;
    std::cerr << ", " << fixed(rate, rate < 10 ? 1 : 0) << "x real time; truth and clock on "
              << a.dds.describe() << "\n";
    Simulation sim(world, config, &link);
    SimTopicSchedule schedule(&topics, idl::ClockPacing::kPaced, rate);
    run_paced(sim, &link, &schedule, config.first_drone_id, rate, a.json);
    end_run(sim, config.first_drone_id, &schedule, &link, &topics, a.linger_s);
    const auto& c = link.counters();
    const std::string text = "CRTP over UDP at " + fixed(rate, rate < 10 ? 1 : 0) +
                             "x real time (datagrams in " + std::to_string(c.datagrams_in) +
                             ", out " + std::to_string(c.datagrams_out) + ", bad " +
                             std::to_string(c.bad_datagrams) + ", commands applied " +
                             std::to_string(c.commands_applied) + ")";
    rc = report_serve(a, world, sim, text);
  }
  participant.reset();
  return rc;
}

int run_serve(const ServeArgs& a) {
  World world;
  if (!load_or_report(a.world, &world)) return kExitUsage;
  RunOptions options;
  options.seed = a.seed;
  options.drones = a.drones;
  if (!std::isnan(a.duration)) options.duration_s = a.duration;
  if (a.positioning != "world") options.absolute_positioning = a.positioning == "absolute";
  const dds::ParticipantConfig dds_config = a.dds.participant_config("tofpilot sim serve");
  // Emulated Crazyflies run on the wall clock (the bridge is real time): real time by default.
  const double rate = a.realtime ? 1.0 : (a.rate > 0.0 || a.crtp_udp_port == 0 ? a.rate : 1.0);
  if (a.crtp_udp_port != 0 && (a.hold_after_given || a.land_after_given)) {
    std::cerr << "error: --hold-after / --land-after: with --crtp-udp the deadman is the "
                 "bridge's (tofpilot bridge --hold-after / --land-after) and the drone's own "
                 "watchdog\n";
    return kExitUsage;
  }
  if (rate <= 0.0 && (a.hold_after_given || a.land_after_given)) {
    std::cerr << "error: --hold-after / --land-after: the deadman runs only with --realtime or "
                 "--rate (in lockstep the simulator waits for every answer)\n";
    return kExitUsage;
  }
  if (a.land_after_given && a.hold_after_s <= 0.0) {
    std::cerr << "error: --land-after: there is no deadman with --hold-after 0\n";
    return kExitUsage;
  }
  if (a.land_after_s > 0.0 && a.land_after_s <= a.hold_after_s) {
    std::cerr << "error: --land-after " << a.land_after_s << ": must be longer than --hold-after "
              << a.hold_after_s << " (or 0: hold until the battery runs low)\n";
    return kExitUsage;
  }
  host::catch_stop_signals();
  const auto stopped = [] { return g_serve_stop.load(); };
  try {
    const SimConfig config = make_sim_config(world, options);
    if (a.crtp_udp_port != 0) return run_serve_crtp(a, world, config, dds_config, rate);
    if (rate <= 0.0) {
      DdsLockstepOptions link_options;
      link_options.dds = dds_config;
      link_options.takeoff = !a.no_takeoff;
      link_options.takeoff_height_m = static_cast<float>(world.run.cruise_height_m);
      DdsLockstepController link(link_options);
      SimTopicWriters topics(link.participant());
      std::cerr << "tofpilot sim serve: " << world.name << ", " << a.drones << " drone(s), "
                << a.dds.describe() << ", lockstep; waiting for an avoidance "
                << "participant (tofpilot avoid --lockstep)\n";
      if (!link.wait_for_peer(std::chrono::milliseconds(static_cast<long>(a.wait_peer_s * 1000)),
                              a.wait_readers)) {
        std::cerr
            << "error: no avoidance participant"
            << (a.wait_readers > 1 ? " and " + std::to_string(a.wait_readers - 1) + " more readers"
                                   : std::string())
            << " matched within " << a.wait_peer_s
            << " s (start `tofpilot avoid --lockstep` on the same --dds/--domain/--network)\n";
        return kExitRuntime;
      }
      if (a.wait_readers > 1) {
        // Matched on our side; the extra readers (a recorder) may match our writers up to one
        // participant announcement (1 s) later, and drop what we send until then.
        std::this_thread::sleep_for(std::chrono::seconds(1));
      }
      Simulation sim(world, config, &link);
      SimTopicSchedule schedule(&topics, idl::ClockPacing::kLockstep, 0.0);
      {
        ProgressBar bar(!a.json);
        double next_progress_s = 0.0;
        while (!stopped() && sim.step()) {
          schedule.after_step(sim, config.first_drone_id);
          if (sim.time_s() >= next_progress_s) {
            bar.update(
                sim.time_s(), config.max_time_s,
                fixed(sim.time_s(), 0) + " / " + fixed(config.max_time_s, 0) + " s simulated");
            next_progress_s += 1.0;
          }
        }
      }
      end_run(sim, config.first_drone_id, &schedule, &link, &topics, a.linger_s);
      const auto& c = link.counters();
      const std::string text = "in lockstep (frames sent " + std::to_string(c.frames_sent) +
                               ", resent " + std::to_string(c.frames_resent) + ", unanswered " +
                               std::to_string(c.frames_unanswered) + ", commands applied " +
                               std::to_string(c.commands_applied) + ")";
      const int rc = report_serve(a, world, sim, text);
      return rc != 0 ? rc : (c.frames_unanswered == 0 ? 0 : kExitRuntime);
    }

    auto participant = dds::Participant::create(dds_config);
    DdsPacedOptions paced;
    paced.takeoff = !a.no_takeoff;
    paced.takeoff_height_m = static_cast<float>(world.run.cruise_height_m);
    paced.hold_after_s = a.hold_after_s;
    paced.land_after_s = a.land_after_s;
    int rc = 0;
    {
      DdsPacedController link(*participant, paced);
      SimTopicWriters topics(*participant);
      std::cerr << "tofpilot sim serve: " << world.name << ", " << a.drones << " drone(s), "
                << a.dds.describe() << ", " << fixed(rate, rate < 10 ? 1 : 0)
                << "x real time; deadman hold after " << fixed(a.hold_after_s, 1)
                << " s, land after " << fixed(a.land_after_s, 1) << " s\n";
      Simulation sim(world, config, &link);
      SimTopicSchedule schedule(&topics, idl::ClockPacing::kPaced, rate);
      run_paced(sim, &link, &schedule, config.first_drone_id, rate, a.json);
      end_run(sim, config.first_drone_id, &schedule, &link, &topics, a.linger_s);
      const auto& c = link.counters();
      const std::string text = "at " + fixed(rate, rate < 10 ? 1 : 0) +
                               "x real time (states sent " + std::to_string(c.states_sent) +
                               ", frames sent " + std::to_string(c.frames_sent) +
                               ", commands applied " + std::to_string(c.commands_applied) +
                               ", deadman holds " + std::to_string(c.holds) +
                               ", deadman landings " + std::to_string(c.deadman_landings) + ")";
      rc = report_serve(a, world, sim, text);
    }
    participant.reset();
    return rc;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << option_error(e.what()) << "\n";
    return kExitUsage;
  } catch (const dds::DdsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  } catch (const CrtpUdpError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

int run_worlds() {
  for (const auto& name : bundled_world_names()) {
    try {
      const World w = load_world(name);
      std::cout << name << ": " << w.description << " (" << w.obstacles.size() << " obstacles, "
                << w.people.size() << " people, " << w.spawns.size() << " spawns)\n";
    } catch (const WorldError& e) {
      std::cout << name << ": cannot load: " << e.what() << "\n";
      return kExitRuntime;
    }
  }
  return 0;
}

}  // namespace

int run_bench(double sim_seconds, const std::string& world_name);  // bench_command.cpp

void add_commands(CLI::App& app, int* exit_code) {
  CLI::App* sim = app.add_subcommand(
      "sim",
      "2-D kinematic multi-drone simulator with VL53L5CX emulation, flown by the paper policy.");
  sim->require_subcommand(1, 1);

  auto run_args = std::make_shared<RunArgs>();
  CLI::App* run = sim->add_subcommand(
      "run",
      "Fly drones in a world with the paper policy and print a summary per drone.\n"
      "Worlds: a bundled name (see 'tofpilot sim worlds') or a YAML file (docs/world-format.md).");
  run->add_option("--world", run_args->world, "World name or YAML file")->required();
  run->add_option("--vmax", run_args->vmax, "Maximum forward speed in m/s (default: the world's)")
      ->check(CLI::Range(0.05, 5.0));
  run->add_option("--seed", run_args->seed, "Seed of every random source")->capture_default_str();
  run->add_option("--drones", run_args->drones, "Number of drones (one per world spawn)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  run->add_option("--duration", run_args->duration,
                  "Flight time in s before the drones land (default: the world's)")
      ->check(CLI::Range(1.0, 86400.0));
  run->add_option("--cruise-height", run_args->cruise_height,
                  "Cruise height in m (default: the world's)")
      ->check(CLI::Range(0.2, 1.2));
  run->add_option("--steering", run_args->steering, "on, off or world (the world's setting)")
      ->check(CLI::IsMember({"on", "off", "world"}))
      ->capture_default_str();
  run->add_option("--positioning", run_args->positioning,
                  "flow (flow deck: the position drifts), absolute (Lighthouse-like: what "
                  "swarms need to keep apart) or world (the world's setting)")
      ->check(CLI::IsMember({"flow", "absolute", "world"}))
      ->capture_default_str();
  run->add_option("--swarm-guard", run_args->swarm_guard,
                  "on: drones keep apart using each other's reported positions; off: the paper "
                  "policy alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  run->add_option("--plot", run_args->plot, "Write an SVG floor plan with the trajectories");
  run->add_option("--colour-by", run_args->colour_by,
                  "Trajectory colour in the plot: speed or time")
      ->check(CLI::IsMember({"speed", "time"}))
      ->capture_default_str();
  run->add_flag("--json", run_args->json, "One JSON object per drone on stdout (no progress bar)");
  run->add_option("--zones", run_args->zones, "ToF zones per side: 8 (8x8) or 4 (4x4)")
      ->check(CLI::IsMember({4, 8}))
      ->capture_default_str();
  run->add_option("--tof-hz", run_args->tof_hz,
                  "ToF frame rate in Hz (default 15 at 8x8, 60 at 4x4; must divide 300)");
  run->add_flag("--ideal-sensor", run_args->ideal_sensor,
                "Exact distances, every hit valid (isolates the policy from sensor effects)");
  run->callback([run_args, exit_code] { *exit_code = run_run(*run_args); });

  auto sweep_args = std::make_shared<SweepArgs>();
  CLI::App* sweep = sim->add_subcommand(
      "sweep", "The paper's reliability test: many flights per speed, crash-free rate and means.");
  sweep->add_option("--world", sweep_args->world, "World name or YAML file")->required();
  sweep->add_option("--vmax", sweep_args->vmax_list, "Comma-separated speeds in m/s")
      ->capture_default_str();
  sweep
      ->add_option("--flights", sweep_args->flights,
                   "Flights per speed (flight k: spawn k, seed+k)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sweep
      ->add_option("--jobs", sweep_args->jobs,
                   "Flights run in parallel (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sweep->add_option("--seed", sweep_args->seed, "Base seed")->capture_default_str();
  sweep
      ->add_option("--duration", sweep_args->duration,
                   "Flight time per flight in s (default: the world's)")
      ->check(CLI::Range(1.0, 86400.0));
  sweep->add_option("--format", sweep_args->format, "table, csv or json")
      ->check(CLI::IsMember({"table", "csv", "json"}))
      ->capture_default_str();
  sweep->add_flag("--json", sweep_args->json, "Same as --format json");
  sweep->add_option("--plot", sweep_args->plot, "Write an SVG bar chart like the paper's figure");
  sweep->callback([sweep_args, exit_code] { *exit_code = run_sweep_command(*sweep_args); });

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

  auto serve_args = std::make_shared<ServeArgs>();
  CLI::App* serve = sim->add_subcommand(
      "serve",
      "Run the simulator as a DDS participant: publishes tofpilot/state, tofpilot/depth, "
      "tofpilot/truth (ground truth) and tofpilot/clock (simulation time), applies "
      "tofpilot/command with the Crazyflie's watchdog.\n"
      "Default lockstep: waits for each frame's answer from `tofpilot avoid --lockstep`, so the "
      "flight is the same at any speed (and the same as `sim run`).\n"
      "--realtime / --rate X: runs on its own clock at X times real time and applies commands as "
      "they arrive (`tofpilot avoid` without --lockstep), with the bridge's deadman: no "
      "setpoint for --hold-after s holds a drone in place, --land-after s lands it.\n"
      "--crtp-udp PORT: each drone is an emulated Crazyflie on udp://127.0.0.1:PORT+i instead "
      "(one CRTP packet per datagram, as a SITL), flown through `tofpilot bridge`; paced, real "
      "time unless --rate is given.\n"
      "Ctrl-C ends the run and prints the summary. All traffic stays on 127.0.0.1 unless "
      "--network lan is given.");
  serve->add_option("--world", serve_args->world, "World name or YAML file")->required();
  serve->add_option("--drones", serve_args->drones, "Number of drones (one per world spawn)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  serve->add_option("--seed", serve_args->seed, "Seed of every random source")
      ->capture_default_str();
  serve
      ->add_option("--duration", serve_args->duration,
                   "Flight time in s; the run ends 20 s later (default: the world's)")
      ->check(CLI::Range(1.0, 86400.0));
  dds::add_dds_options(serve, &serve_args->dds);
  serve->add_flag("--no-takeoff", serve_args->no_takeoff,
                  "Do not take the drones off at the start (the ground or avoid does)");
  serve
      ->add_option("--wait-peer", serve_args->wait_peer_s,
                   "Seconds to wait for the avoidance participant")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  serve
      ->add_option("--wait-readers", serve_args->wait_readers,
                   "Lockstep: start once this many readers of tofpilot/depth and tofpilot/state "
                   "are matched, then 1 s more for their side of discovery (2 = avoid and a "
                   "`tofpilot record`, which then gets the first frame too: a lockstep flight "
                   "takes well under a second)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  CLI::Option* realtime =
      serve->add_flag("--realtime", serve_args->realtime, "Run paced at real time (= --rate 1)");
  serve->add_option("--rate", serve_args->rate, "Run paced at this many times real time")
      ->check(CLI::Range(0.01, 1000.0))
      ->excludes(realtime);
  CLI::Option* hold_after =
      serve
          ->add_option("--hold-after", serve_args->hold_after_s,
                       "Paced: hold a drone in place after this many s without a setpoint (0 = "
                       "never; the drone's watchdog then cuts its motors after 2 s)")
          ->check(CLI::Range(0.0, 0.45))
          ->capture_default_str();
  CLI::Option* land_after =
      serve
          ->add_option("--land-after", serve_args->land_after_s,
                       "Paced: land a held drone after this many s without a setpoint (0 = never)")
          ->check(CLI::Range(0.0, 3600.0))
          ->capture_default_str();
  serve
      ->add_option("--crtp-udp", serve_args->crtp_udp_port,
                   "Emulated Crazyflies on UDP from this port (drone i on PORT+i), flown by "
                   "`tofpilot bridge` instead of DDS")
      ->check(CLI::Range(1024, 65535));
  serve->add_option("--positioning", serve_args->positioning, "flow, absolute or world")
      ->check(CLI::IsMember({"flow", "absolute", "world"}))
      ->capture_default_str();
  serve->add_flag("--json", serve_args->json, "One JSON object per drone on stdout");
  serve->add_option("--plot", serve_args->plot, "Write an SVG floor plan with the trajectories");
  serve
      ->add_option("--linger", serve_args->linger_s,
                   "Stay this many s after the run, so late joiners get the final states")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  serve->callback([serve_args, hold_after, land_after, exit_code] {
    serve_args->hold_after_given = hold_after->count() > 0;
    serve_args->land_after_given = land_after->count() > 0;
    *exit_code = run_serve(*serve_args);
  });

  CLI::App* worlds = sim->add_subcommand("worlds", "List the bundled worlds.");
  worlds->callback([exit_code] { *exit_code = run_worlds(); });
}

}  // namespace tofpilot::sim::cli
