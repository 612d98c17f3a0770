// SPDX-License-Identifier: Apache-2.0
// `tofpilot avoid`: one avoidance core per drone behind DDS.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "tofpilot/avoid/avoid_participant.hpp"
#include "tofpilot/avoid/commands.hpp"
#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/signals.hpp"

namespace tofpilot::avoid::cli {
namespace {

std::atomic<bool>& g_stop = host::stop_flag();  // SIGINT, SIGTERM

std::string sender_hex(std::uint32_t sender) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", sender);
  return buf;
}

struct AvoidArgs {
  std::string drones = "all";
  std::string policy = "paper";
  dds::DdsCliOptions dds;
  float vmax = 1.0f;
  float cruise_height = 0.6f;
  std::string steering = "on";
  double flight_time = 0.0;
  bool auto_takeoff = false;
  bool lockstep = false;
  std::string swarm_guard = "on";
};

bool parse_drones(const std::string& text, std::set<std::uint16_t>* out, std::string* bad) {
  if (text == "all") return true;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 0 || v > 65535) {
      *bad = item;
      return false;
    }
    out->insert(static_cast<std::uint16_t>(v));
  }
  return !out->empty();
}

int run_avoid(const AvoidArgs& a) {
  AvoidParticipantOptions options;
  std::string bad;
  if (!parse_drones(a.drones, &options.drones, &bad)) {
    std::cerr << "error: --drones: '" << bad
              << "' is not a drone id 0-65535 (all, or e.g. 1,2,5)\n";
    return host::kExitUsage;
  }
  options.dds = a.dds.participant_config("tofpilot avoid");
  options.service.params.max_vx_mps = a.vmax;
  options.service.params.default_height_m = a.cruise_height;
  options.service.steering = a.steering == "on";
  options.service.flight_time_s = a.flight_time;
  options.service.auto_takeoff = a.auto_takeoff;
  options.service.ack_every_frame = a.lockstep;
  options.service.swarm.enabled = a.swarm_guard == "on";
  (void)parse_policy(a.policy, &options.service.policy);  // checked by the option
  host::catch_stop_signals();
  try {
    AvoidParticipant participant(options, &std::cerr);
    std::cerr << "tofpilot avoid: " << a.dds.describe() << ", policy " << a.policy << ", drones "
              << a.drones << (a.lockstep ? ", lockstep acks" : "") << ", sender "
              << sender_hex(participant.service().config().sender) << "\n";
    participant.run(g_stop);
    std::cerr << "tofpilot avoid: stopped after " << participant.frames_handled()
              << " depth frames\n";
  } catch (const dds::DdsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return host::kExitRuntime;
  }
  return 0;
}

}  // namespace

void add_avoid_command(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<AvoidArgs>();
  CLI::App* cmd = app.add_subcommand(
      "avoid",
      "Run one avoidance core per drone behind DDS: subscribes tofpilot/depth, tofpilot/state "
      "and tofpilot/command (the ground's take-off, land, stop), publishes tofpilot/command and "
      "tofpilot/decision. No frame for 3 sensor periods: stop and hold. Ctrl-C stops it.\n"
      "All traffic stays on 127.0.0.1 unless --network lan is given.");
  cmd->add_option("--drones", args->drones, "all, or a comma-separated list of drone ids")
      ->capture_default_str();
  cmd->add_option("--policy", args->policy,
                  "paper: the paper's decision tree, frame-exact; tofpilot: remembers what it "
                  "saw, flies at a speed it can stop at (docs/onboard.md)")
      ->check(CLI::IsMember({"paper", "tofpilot"}))
      ->capture_default_str();
  dds::add_dds_options(cmd, &args->dds);
  cmd->add_option("--vmax", args->vmax, "Maximum forward speed in m/s")
      ->check(CLI::Range(0.05f, 5.0f))
      ->capture_default_str();
  cmd->add_option("--cruise-height", args->cruise_height, "Cruise height in m")
      ->check(CLI::Range(0.2f, 1.2f))
      ->capture_default_str();
  cmd->add_option("--steering", args->steering, "on, or off (yaw rate 0: braking tests)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--flight-time", args->flight_time,
                  "Land this long after the first frame, in s (0 = no timer)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  cmd->add_option("--swarm-guard", args->swarm_guard,
                  "on: keep the drones apart using every drone's reported position on "
                  "tofpilot/state (needs positions in one frame, e.g. Lighthouse); off: the "
                  "paper policy alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--auto-takeoff", args->auto_takeoff,
                "Take off every drone seen landed (otherwise the ground commands take-off)");
  cmd->add_flag("--lockstep", args->lockstep,
                "Answer every depth frame with one command (idle if nothing to say), for a "
                "simulator running in lockstep");
  cmd->callback([args, exit_code] { *exit_code = run_avoid(*args); });
}

}  // namespace tofpilot::avoid::cli
