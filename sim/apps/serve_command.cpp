// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim serve`: the simulator as a participant, over DDS (lockstep or paced) or as
// emulated Crazyflies on UDP.
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "sim_cli.hpp"

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"
#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/runner.hpp"
#include "tofpilot/sim/transport/crtp_udp.hpp"
#include "tofpilot/sim/transport/dds_lockstep.hpp"
#include "tofpilot/sim/transport/dds_paced.hpp"

namespace tofpilot::sim::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;
using host::write_file;

struct ServeArgs {
  std::string world;
  int drones = 1;
  std::uint64_t seed = 7;
  double duration = std::numeric_limits<double>::quiet_NaN();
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
  bool end_when_landed = false;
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
      std::cout << summary_json(s, world.name, a.seed, world.run.vmax_mps, sim.time_s()).dump()
                << "\n";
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

/// Checks the combinations CLI11 cannot; says what is wrong on stderr. False: a usage error.
bool serve_args_ok(const ServeArgs& a, double rate) {
  if (a.crtp_udp_port != 0 && (a.hold_after_given || a.land_after_given)) {
    std::cerr << "error: --hold-after / --land-after: with --crtp-udp the deadman is the "
                 "bridge's (tofpilot bridge --hold-after / --land-after) and the drone's own "
                 "watchdog\n";
    return false;
  }
  if (rate <= 0.0 && (a.hold_after_given || a.land_after_given)) {
    std::cerr << "error: --hold-after / --land-after: the deadman runs only with --realtime or "
                 "--rate (in lockstep the simulator waits for every answer)\n";
    return false;
  }
  if (a.land_after_given && a.hold_after_s <= 0.0) {
    std::cerr << "error: --land-after: there is no deadman with --hold-after 0\n";
    return false;
  }
  if (a.land_after_s > 0.0 && a.land_after_s <= a.hold_after_s) {
    std::cerr << "error: --land-after " << a.land_after_s << ": must be longer than --hold-after "
              << a.hold_after_s << " (or 0: hold until the battery runs low)\n";
    return false;
  }
  return true;
}

/// Lockstep: every frame waits for its answer from `tofpilot avoid --lockstep`.
int run_serve_lockstep(const ServeArgs& a, const World& world, const SimConfig& config,
                       const dds::ParticipantConfig& dds_config) {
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
    std::cerr << "error: no avoidance participant"
              << (a.wait_readers > 1
                      ? " and " + std::to_string(a.wait_readers - 1) + " more readers"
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
    while (!g_serve_stop && sim.step()) {
      schedule.after_step(sim, config.first_drone_id);
      if (sim.time_s() >= next_progress_s) {
        bar.update(sim.time_s(), config.max_time_s,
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

/// Paced at `rate` x real time, commands applied as they arrive, with the deadman.
int run_serve_paced(const ServeArgs& a, const World& world, const SimConfig& config,
                    const dds::ParticipantConfig& dds_config, double rate) {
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
              << "x real time; deadman hold after " << fixed(a.hold_after_s, 1) << " s, land after "
              << fixed(a.land_after_s, 1) << " s\n";
    Simulation sim(world, config, &link);
    SimTopicSchedule schedule(&topics, idl::ClockPacing::kPaced, rate);
    run_paced(sim, &link, &schedule, config.first_drone_id, rate, a.json);
    end_run(sim, config.first_drone_id, &schedule, &link, &topics, a.linger_s);
    const auto& c = link.counters();
    const std::string text =
        "at " + fixed(rate, rate < 10 ? 1 : 0) + "x real time (states sent " +
        std::to_string(c.states_sent) + ", frames sent " + std::to_string(c.frames_sent) +
        ", commands applied " + std::to_string(c.commands_applied) + ", deadman holds " +
        std::to_string(c.holds) + ", deadman landings " + std::to_string(c.deadman_landings) + ")";
    rc = report_serve(a, world, sim, text);
  }
  participant.reset();  // after the writers it made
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
  if (!serve_args_ok(a, rate)) return kExitUsage;
  host::catch_stop_signals();
  try {
    SimConfig config = make_sim_config(world, options);
    // Paced runs are services (drones may land and take off again, a cflib or bridge user
    // connects when they like): they end at --duration + 20 s if given, or when stopped.
    if (rate > 0.0 && !a.end_when_landed) {
      config.end_when_all_down = false;
      if (std::isnan(a.duration)) config.max_time_s = std::numeric_limits<double>::infinity();
      // Bounded memory without an end: the last 10 to 20 minutes of each track (plots).
      config.max_track_points = static_cast<std::size_t>(20.0 * 60.0 * config.track_rate_hz);
    }
    if (a.crtp_udp_port != 0) return run_serve_crtp(a, world, config, dds_config, rate);
    if (rate <= 0.0) return run_serve_lockstep(a, world, config, dds_config);
    return run_serve_paced(a, world, config, dds_config, rate);
  } catch (const ConfigError& e) {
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

}  // namespace

void add_serve_command(CLI::App* sim, int* exit_code) {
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
  serve
      ->add_option("--world", serve_args->world,
                   "World: a bundled name, room:<seed> (a generated room) or a YAML file")
      ->required();
  serve->add_option("--drones", serve_args->drones, "Number of drones (one per world spawn)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  serve->add_option("--seed", serve_args->seed, "Seed of every random source")
      ->capture_default_str();
  serve
      ->add_option("--duration", serve_args->duration,
                   "Flight time in s; the run ends 20 s later (default: the world's; paced "
                   "runs without --end-when-landed: no end until Ctrl-C)")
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
  serve->add_flag("--end-when-landed", serve_args->end_when_landed,
                  "Paced and --crtp-udp: end once every drone has flown and is down again (a "
                  "flight, as lockstep always is); without it a paced run is a service that "
                  "ends at --duration + 20 s, or only when stopped if --duration is not given");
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
}

}  // namespace tofpilot::sim::cli
