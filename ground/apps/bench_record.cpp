// SPDX-License-Identifier: Apache-2.0
// `tofpilot bench record`: a swarm's traffic (per drone 15 Hz depth, 100 Hz state, 15 Hz
// commands) published from this process and recorded by a `tofpilot record` child process;
// samples counted per topic on both sides (sent here, found in the file), the recorder's CPU
// and the file's MB/s. Runs the default zstd recording and an uncompressed baseline in the
// same run. Last line: `record: samples/s=<n> lost=<n> cpu%=<x> MB/s=<x>`. Loopback only.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/ground/commands.hpp"
#include "tofpilot/ground/mcap.hpp"
#include "tofpilot/host/child_process.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"

namespace tofpilot::ground::cli {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct BenchArgs {
  int drones = 100;
  double duration_s = 60;
  std::string dds = "fastdds";
  std::string recorder_dds = "cyclone";
  std::uint32_t domain = 90;
  bool baseline = true;
  std::string keep;  ///< keep the recording here
};

struct RunResult {
  std::map<std::string, std::uint64_t> sent;
  std::map<std::string, std::uint64_t> recorded;
  std::uint64_t lost = 0;
  double seconds = 0;
  double recorder_cpu_s = 0;
  std::uint64_t bytes = 0;
  bool ok = true;
  std::string error;
};

std::map<std::string, std::uint64_t> counts_in(const std::filesystem::path& file) {
  std::map<std::string, std::uint64_t> out;
  try {
    const mcap::File f = mcap::File::read(file);
    for (const mcap::Message& m : f.messages) ++out[f.channels.at(m.channel_id).topic];
  } catch (const std::exception&) {  // not created yet
  }
  return out;
}

// Ctrl-C (the recorder closes its file), 10 s to exit, then SIGKILL.
void stop_child(host::ChildProcess& child) { child.stop(10s); }

RunResult run_once(const BenchArgs& a, const std::string& compression,
                   const std::filesystem::path& dir) {
  RunResult r;
  const auto file = dir / ("bench_" + compression + ".mcap");
  const auto log = dir / ("record_" + compression + ".log");
  std::filesystem::remove(file);
  host::ChildProcess rec = host::ChildProcess::self(
      {"record", "-o", file.string(), "--dds", a.recorder_dds, "--domain", std::to_string(a.domain),
       "--topics", "tofpilot/depth,tofpilot/state,tofpilot/command", "--compression", compression,
       "--chunk-age", "0.5"},
      {log.string(), log.string()});
  dds::ParticipantConfig pc;
  pc.vendor = dds::parse_vendor(a.dds).value_or(dds::Vendor::kFastDds);
  pc.domain_id = a.domain;
  pc.name = "tofpilot bench record";
  auto participant = dds::Participant::create(pc);
  auto depth = participant->create_writer<idl::DepthFrame>();
  auto state = participant->create_writer<idl::DroneState>();
  auto command = participant->create_writer<idl::Command>();
  // Both sides of discovery before the first sample (the recorder says when it matched).
  const auto discovery_end = Clock::now() + 20s;
  for (;;) {
    const std::string l = host::read_file(log);
    const bool recorder_side = l.find("tofpilot/depth: 1 writer matched") != std::string::npos &&
                               l.find("tofpilot/state: 1 writer matched") != std::string::npos &&
                               l.find("tofpilot/command: 1 writer matched") != std::string::npos;
    if (recorder_side && depth->status().matched > 0 && state->status().matched > 0 &&
        command->status().matched > 0)
      break;
    if (Clock::now() > discovery_end) {
      stop_child(rec);
      r.ok = false;
      r.error = "the recorder did not match within 20 s: " + l;
      return r;
    }
    std::this_thread::sleep_for(10ms);
  }

  idl::DepthFrame f{};
  f.resolution = 8;
  for (std::size_t z = 0; z < 64; ++z) {
    f.distance_mm[z] = static_cast<std::int16_t>(400 + 37 * z);
    f.nb_target[z] = 1;
    f.status[z] = 5;
  }
  idl::DroneState s{};
  s.flight_mode = idl::FlightMode::kFlying;
  s.battery_v = 3.9F;
  idl::Command c{};
  c.mode = idl::CommandMode::kVelocity;
  c.source_id = idl::command_source::kAvoid;
  c.z_m = 0.5F;
  const auto n = static_cast<std::uint16_t>(a.drones);
  const double cpu0 = rec.cpu_seconds_so_far();
  const auto start = Clock::now();
  const auto ticks = static_cast<std::uint64_t>(a.duration_s * 100);  // 100 Hz state ticks
  std::uint32_t frame = 0;
  for (std::uint64_t tick = 0; tick < ticks; ++tick) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(tick * 10'000));
    const auto stamp = static_cast<std::uint64_t>(tick) * 10'000'000ULL;
    for (std::uint16_t d = 1; d <= n; ++d) {
      s.drone_id = d;
      s.seq = static_cast<std::uint32_t>(tick);
      s.stamp_ns = stamp;
      s.position_m = {0.01F * static_cast<float>(tick % 1000), static_cast<float>(d), 0.5F};
      if (state->write(s)) ++r.sent["tofpilot/state"];
    }
    // 15 Hz: a frame whenever the 100 Hz clock passes the next 1/15 s.
    if (tick * 15 / 100 >= frame) {
      for (std::uint16_t d = 1; d <= n; ++d) {
        f.drone_id = d;
        f.seq = frame;
        f.drone_stamp_ns = stamp;
        if (depth->write(f)) ++r.sent["tofpilot/depth"];
        c.drone_id = d;
        c.seq = frame;
        c.stamp_ns = stamp;
        c.vx_mps = 0.001F * static_cast<float>(frame % 500);
        if (command->write(c)) ++r.sent["tofpilot/command"];
      }
      ++frame;
    }
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu1 = rec.cpu_seconds_so_far();
  r.recorder_cpu_s = cpu1 - cpu0;
  (void)state->wait_for_acknowledgments(5s);
  (void)command->wait_for_acknowledgments(5s);
  // The recorder writes a chunk at least every 0.5 s: read the file until everything is there
  // or nothing more arrives for 2 s.
  std::uint64_t sent_total = 0;
  for (const auto& [t, v] : r.sent) sent_total += v;
  std::uint64_t last_total = 0;
  auto last_progress = Clock::now();
  for (;;) {
    r.recorded = counts_in(file);
    std::uint64_t total = 0;
    for (const auto& [t, v] : r.recorded) total += v;
    if (total >= sent_total) break;
    if (total != last_total) {
      last_total = total;
      last_progress = Clock::now();
    } else if (Clock::now() - last_progress > 2s) {
      break;
    }
    std::this_thread::sleep_for(100ms);
  }
  depth.reset();
  state.reset();
  command.reset();
  participant.reset();
  stop_child(rec);
  r.recorded = counts_in(file);
  for (const auto& [topic, sent] : r.sent) {
    const std::uint64_t got = r.recorded.count(topic) != 0 ? r.recorded.at(topic) : 0;
    r.lost += sent > got ? sent - got : 0;
  }
  r.bytes = std::filesystem::exists(file) ? std::filesystem::file_size(file) : 0;
  if (!a.keep.empty() && compression == "zstd") {
    std::filesystem::copy_file(file, a.keep, std::filesystem::copy_options::overwrite_existing);
  }
  std::filesystem::remove(file);
  return r;
}

int run_bench(const BenchArgs& a) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("tofpilot_bench_record_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::printf(
      "bench record: %d drones x (15 Hz depth + 100 Hz state + 15 Hz commands) for %.0f s, %s -> "
      "recorder on %s\n",
      a.drones, a.duration_s, a.dds.c_str(), a.recorder_dds.c_str());
  std::vector<std::pair<std::string, RunResult>> runs;
  for (const std::string& compression :
       a.baseline ? std::vector<std::string>{"none", "zstd"} : std::vector<std::string>{"zstd"}) {
    RunResult r = run_once(a, compression, dir);
    if (!r.ok) {
      std::cerr << "error: " << r.error << "\n";
      std::filesystem::remove_all(dir);
      return host::kExitRuntime;
    }
    std::uint64_t sent = 0;
    std::uint64_t got = 0;
    for (const auto& [topic, v] : r.sent) {
      const std::uint64_t g = r.recorded.count(topic) != 0 ? r.recorded.at(topic) : 0;
      sent += v;
      got += g;
      std::printf("  %-6s %-18s sent %9llu  recorded %9llu  lost %llu\n", compression.c_str(),
                  topic.c_str(), static_cast<unsigned long long>(v),
                  static_cast<unsigned long long>(g),
                  static_cast<unsigned long long>(v > g ? v - g : 0));
    }
    std::printf(
        "  %-6s %.0f samples/s, recorder cpu %.1f%% of one core, %.2f MB/s to disk (%.1f MB)\n",
        compression.c_str(), static_cast<double>(got) / r.seconds,
        100.0 * r.recorder_cpu_s / r.seconds, static_cast<double>(r.bytes) / 1e6 / r.seconds,
        static_cast<double>(r.bytes) / 1e6);
    runs.emplace_back(compression, r);
  }
  std::filesystem::remove_all(dir);
  const RunResult& z = runs.back().second;
  std::uint64_t got = 0;
  for (const auto& [t, v] : z.recorded) got += v;
  if (runs.size() == 2) {
    const RunResult& b = runs.front().second;
    std::printf("zstd vs uncompressed (same run): cpu %.2fx, bytes %.2fx\n",
                z.recorder_cpu_s / std::max(1e-9, b.recorder_cpu_s),
                static_cast<double>(z.bytes) / std::max<double>(1.0, static_cast<double>(b.bytes)));
  }
  std::printf("record: samples/s=%.0f lost=%llu cpu%%=%.1f MB/s=%.2f\n",
              static_cast<double>(got) / z.seconds, static_cast<unsigned long long>(z.lost),
              100.0 * z.recorder_cpu_s / z.seconds, static_cast<double>(z.bytes) / 1e6 / z.seconds);
  return z.lost == 0 && (runs.size() < 2 || runs.front().second.lost == 0) ? host::kExitOk
                                                                           : host::kExitRuntime;
}

}  // namespace

void add_record_bench(CLI::App& app, int* exit_code) {
  CLI::App* bench = app.get_subcommand("bench");
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = bench->add_subcommand(
      "record",
      "The recorder under a swarm's load: per drone 15 Hz depth, 100 Hz state and 15 Hz "
      "commands published from this process, recorded by a `tofpilot record` process (zstd, and "
      "an uncompressed baseline in the same run); samples counted per topic on both sides, the "
      "recorder's CPU and the file's MB/s. Exit 1 if any sample was lost. Last line: `record: "
      "samples/s=<n> lost=<n> cpu%=<x> MB/s=<x>` (the zstd run). Loopback only.");
  cmd->add_option("--drones", a->drones, "Drones")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--duration", a->duration_s, "Seconds of traffic per run")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--dds", a->dds, "Vendor of the publishers")
      ->check(CLI::IsMember({"fastdds", "cyclone"}))
      ->capture_default_str();
  cmd->add_option("--recorder-dds", a->recorder_dds, "Vendor of the recorder")
      ->check(CLI::IsMember({"fastdds", "cyclone"}))
      ->capture_default_str();
  cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str();
  cmd->add_flag("!--no-baseline", a->baseline, "Skip the uncompressed baseline run");
  cmd->add_option("--keep", a->keep, "Keep the zstd recording at this path");
  cmd->callback([a, exit_code] { *exit_code = run_bench(*a); });
}

}  // namespace tofpilot::ground::cli
