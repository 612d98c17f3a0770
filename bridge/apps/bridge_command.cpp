// SPDX-License-Identifier: Apache-2.0
// `tofpilot bridge --config crazyflies.yaml`: the Crazyflies of a config file on the DDS
// topics, one thread per drone (docs/bridge.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "tofpilot/bridge/commands.hpp"
#include "tofpilot/bridge/crazyradio.hpp"
#include "tofpilot/bridge/drone_bridge.hpp"
#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/dds/estop_inbox.hpp"
#include "tofpilot/dds/participant.hpp"
#include "tofpilot/host/error.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/signals.hpp"

namespace tofpilot::bridge::cli {

namespace {

using host::kExitRuntime;
using host::kExitUsage;

std::atomic<bool>& g_stop = host::stop_flag();  // SIGINT, SIGTERM

struct BridgeArgs {
  std::string config;
  std::string toc_cache;
  double duration_s = 0.0;
  dds::DdsCliOptions dds;
};

/// The bridge's endpoints. Members are destroyed in reverse order: the endpoints before the
/// participant that made them.
struct BridgeTopics {
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Writer<idl::DroneState>> states;
  std::unique_ptr<dds::Writer<idl::DepthFrame>> frames;
  std::unique_ptr<dds::Writer<idl::LinkStatus>> link_status;
  std::unique_ptr<dds::Reader<idl::Command>> commands;
  std::mutex write_mutex;  // one writer per topic, written from every drone's thread

  /// @throws dds::DdsError
  explicit BridgeTopics(const dds::ParticipantConfig& config)
      : participant(dds::Participant::create(config)),
        states(participant->create_writer<idl::DroneState>()),
        frames(participant->create_writer<idl::DepthFrame>()),
        link_status(participant->create_writer<idl::LinkStatus>()),
        commands(participant->create_reader<idl::Command>()) {}
  ~BridgeTopics() {
    commands.reset();
    link_status.reset();
    frames.reset();
    states.reset();
  }
  BridgeTopics(const BridgeTopics&) = delete;
  BridgeTopics& operator=(const BridgeTopics&) = delete;

  /// What a DroneBridge publishes through, under the write mutex.
  DroneBridge::Outputs outputs(std::function<void(const std::string&)> log) {
    DroneBridge::Outputs out;
    out.state = [this](const idl::DroneState& s) {
      std::lock_guard<std::mutex> lock(write_mutex);
      states->write(s);
    };
    out.depth = [this](const idl::DepthFrame& f) {
      std::lock_guard<std::mutex> lock(write_mutex);
      frames->write(f);
    };
    out.link = [this](const idl::LinkStatus& s) {
      std::lock_guard<std::mutex> lock(write_mutex);
      link_status->write(s);
    };
    out.event = std::move(log);
    return out;
  }
};

/// One link per drone, in the config's order; a wrong URI or a missing radio throws LinkError
/// before anything flies.
std::vector<std::unique_ptr<Link>> open_links(const BridgeConfig& config,
                                              std::unique_ptr<RadioPool>* radios) {
  std::vector<std::unique_ptr<Link>> links;
  for (const DroneEntry& d : config.drones) {
    if (d.uri.rfind("radio://", 0) == 0 && !*radios) {
      *radios = std::make_unique<RadioPool>(make_libusb_bus());
    }
    links.push_back(open_link(d.uri, radios->get()));
  }
  return links;
}

/// Hands each command to its drone's bridge until Ctrl-C or the duration; returns the commands
/// for drones no bridge here flies (another bridge's, or simulated drones').
std::uint64_t route_commands(const BridgeArgs& a, dds::Reader<idl::Command>& commands,
                             std::map<std::uint16_t, std::unique_ptr<DroneBridge>>& bridges,
                             std::chrono::steady_clock::time_point start) {
  std::vector<idl::Command> in;
  std::uint64_t for_others = 0;
  while (!g_stop) {
    if (a.duration_s > 0.0 &&
        std::chrono::steady_clock::now() - start > std::chrono::duration<double>(a.duration_s)) {
      break;
    }
    commands.wait(std::chrono::milliseconds(20));
    in.clear();
    commands.take(&in);
    for (const idl::Command& c : in) {
      // A reset only from tofpilot/estop (a delayed copy here would clear a newer stop).
      if (c.mode == idl::CommandMode::kResetEmergencyStop) continue;
      const auto it = bridges.find(c.drone_id);
      if (it == bridges.end()) {
        ++for_others;
        continue;
      }
      it->second->on_command(c);
    }
  }
  return for_others;
}

int run_bridge(const BridgeArgs& a) {
  BridgeConfig config;
  try {
    config = load_bridge_config(a.config);
  } catch (const BridgeConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitUsage;
  }
  host::catch_stop_signals();
  TocCache cache(a.toc_cache.empty() ? TocCache::default_dir()
                                     : std::filesystem::path(a.toc_cache));
  std::unique_ptr<RadioPool> radios;
  std::vector<std::unique_ptr<Link>> links;
  std::unique_ptr<BridgeTopics> topics;
  try {
    links = open_links(config, &radios);
    topics = std::make_unique<BridgeTopics>(a.dds.participant_config("tofpilot bridge"));
  } catch (const Error& e) {  // LinkError, dds::DdsError
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }

  std::mutex log_mutex;
  const auto start = std::chrono::steady_clock::now();
  auto log = [&](const std::string& text) {
    std::lock_guard<std::mutex> lock(log_mutex);
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "t=%.2f s: ", t);
    std::cerr << stamp << text << "\n";
  };
  std::map<std::uint16_t, std::unique_ptr<DroneBridge>> bridges;
  for (std::size_t i = 0; i < config.drones.size(); ++i) {
    const DroneEntry& d = config.drones[i];
    bridges[d.id] =
        std::make_unique<DroneBridge>(d, std::move(links[i]), &cache, topics->outputs(log));
  }
  std::cerr << "tofpilot bridge: " << bridges.size() << " drone(s) from " << a.config << ", "
            << a.dds.describe() << "; Ctrl-C lands what it flies and stops\n";
  // The emergency stop's own path: straight to the drone's bridge from the middleware thread,
  // never queued behind the command topic.
  std::unique_ptr<dds::EstopInbox> estop;
  try {
    estop = std::make_unique<dds::EstopInbox>(a.dds.participant_config("tofpilot bridge"));
  } catch (const dds::DdsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  estop->on_command([&bridges](const idl::Command& c) {
    const auto it = bridges.find(c.drone_id);
    if (it != bridges.end()) it->second->on_command(c);
  });
  std::vector<std::thread> threads;
  for (auto& [id, b] : bridges) threads.emplace_back([&b = b] { b->run(g_stop); });
  const std::uint64_t for_others = route_commands(a, *topics->commands, bridges, start);
  g_stop = true;
  estop.reset();  // no more stops forwarded to bridges about to go
  for (std::thread& t : threads) t.join();
  topics->link_status->wait_for_acknowledgments(std::chrono::milliseconds(500));
  topics->states->wait_for_acknowledgments(std::chrono::milliseconds(500));
  std::cerr << "tofpilot bridge: stopped (" << for_others
            << " command(s) for drones of no bridge here)\n";
  bridges.clear();  // before the endpoints they write to
  return 0;
}

}  // namespace

void add_bridge_command(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<BridgeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bridge",
      "Put Crazyflies on the DDS topics: for every drone of the config file, over a Crazyradio "
      "PA (radio://) or UDP (udp://, a SITL or `tofpilot sim serve --crtp-udp`), publishes "
      "tofpilot/state, tofpilot/depth (ToF frames from the app channel) and tofpilot/link, and "
      "flies it from tofpilot/command: high-level take-off and land, hover setpoints streamed "
      "at a steady rate, the emergency stop. Deadman: no command for hold_after_s holds "
      "position, land_after_s lands. Drones that do not answer are reported and retried; "
      "after a link loss the log blocks are rebuilt. Format of the file: docs/bridge.md.");
  // (No CLI11 file check: the loader's message names the file, with the usage exit code 2.)
  cmd->add_option("--config", args->config, "The drones: crazyflies.yaml")->required();
  cmd->add_option("--toc-cache", args->toc_cache,
                  "Directory of cached TOCs (default $XDG_CACHE_HOME/tofpilot/toc or "
                  "~/.cache/tofpilot/toc)");
  cmd->add_option("--duration", args->duration_s, "Stop after this many s (0 = until Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  dds::add_dds_options(cmd, &args->dds);
  cmd->callback([args, exit_code] { *exit_code = run_bridge(*args); });
}

}  // namespace tofpilot::bridge::cli
