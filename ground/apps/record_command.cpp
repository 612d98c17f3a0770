// SPDX-License-Identifier: Apache-2.0
// `tofpilot record`: tofpilot topics into an MCAP file.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "recording_cli.hpp"

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/ground/recording.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"

namespace tofpilot::ground::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;

using Clock = std::chrono::steady_clock;

std::atomic<bool>& g_stop = host::stop_flag();  // SIGINT, SIGTERM

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct RecordArgs {
  dds::DdsCliOptions dds;
  std::string output;
  std::vector<std::string> topics;
  std::vector<int> drones;
  std::string compression = "zstd";
  int chunk_kib = 1024;
  double chunk_age_s = 1.0;
  double duration_s = 0;
  std::string world;
  bool json = false;
};

int run_record(const RecordArgs& a) {
  RecorderOptions o;
  o.path = a.output;
  o.topics = a.topics;
  for (const int d : a.drones) o.drones.insert(static_cast<std::uint16_t>(d));
  o.writer.compression = mcap::parse_compression(a.compression).value_or(mcap::Compression::kZstd);
  o.writer.chunk_size_bytes = static_cast<std::size_t>(a.chunk_kib) * 1024U;
  o.max_chunk_age = std::chrono::milliseconds(static_cast<std::int64_t>(a.chunk_age_s * 1000));
  o.participant = a.dds.participant_config("tofpilot record");
  if (!a.world.empty()) o.extra_metadata["world"] = a.world;
  host::catch_stop_signals();
  std::unique_ptr<Recorder> recorder;
  try {
    recorder = std::make_unique<Recorder>(o);
  } catch (const RecordingError& e) {
    std::cerr << "error: --topics: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  const auto start = Clock::now();
  const double cpu0 = cpu_seconds();
  std::cerr << "recording "
            << (a.topics.empty() ? std::string("every tofpilot topic")
                                 : std::to_string(a.topics.size()) + " topics")
            << " from " << a.dds.describe() << " into " << a.output << " ("
            << (a.compression == "none" ? "uncompressed" : a.compression) << " chunks); "
            << (a.duration_s > 0 ? "for " + fixed(a.duration_s, 1) + " s or " : "")
            << "Ctrl-C stops\n"
            << std::flush;
  // Say when a topic gains or loses writers: samples count only from matched writers.
  std::map<std::string, std::uint32_t> matched;
  while (!g_stop && (a.duration_s <= 0 ||
                     Clock::now() - start < std::chrono::duration<double>(a.duration_s))) {
    for (const auto& [topic, n] : recorder->matched_writers()) {
      if (matched[topic] == n) continue;
      matched[topic] = n;
      std::cerr << topic << ": " << n << (n == 1 ? " writer" : " writers") << " matched\n"
                << std::flush;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  try {
    recorder->stop();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu = cpu_seconds() - cpu0;
  const mcap::WriterStats st = recorder->writer_stats();
  std::uint64_t received = 0;
  std::uint64_t written = 0;
  std::uint64_t filtered = 0;
  std::uint64_t missed = 0;
  nlohmann::ordered_json topics = nlohmann::ordered_json::object();
  for (const auto& [topic, c] : recorder->counts()) {
    received += c.received;
    written += c.written;
    filtered += c.filtered;
    missed += c.missed;
    topics[topic] = {{"received", c.received},
                     {"filtered", c.filtered},
                     {"written", c.written},
                     {"missed", c.missed}};
  }
  const std::uint64_t lost = received - filtered - written;
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.output;
    j["duration_s"] = wall;
    j["messages"] = st.messages;
    j["chunks"] = st.chunks;
    j["bytes"] = st.bytes_written;
    j["lost"] = lost;
    j["missed"] = missed;
    j["cpu_pct"] = wall > 0 ? 100.0 * cpu / wall : 0.0;
    j["topics"] = topics;
    std::cout << j.dump() << "\n";
  } else {
    for (const auto& [topic, c] : recorder->counts()) {
      if (c.received == 0) continue;
      std::cout << topic << ": " << c.written << " written"
                << (c.filtered > 0 ? ", " + std::to_string(c.filtered) + " other drones" : "")
                << (c.missed > 0 ? ", " + std::to_string(c.missed) + " never arrived" : "") << "\n";
    }
    std::cout << "recorded " << st.messages << " messages in " << fixed(wall, 1) << " s into "
              << a.output << ": " << fixed(static_cast<double>(st.bytes_written) / 1e6, 2)
              << " MB, " << st.chunks << " chunks, " << lost << " lost here, " << missed
              << " never arrived (sequence gaps)\n";
  }
  return lost == 0 ? 0 : kExitRuntime;
}

}  // namespace

void add_record_command(CLI::App& app, int* exit_code) {
  auto ra = std::make_shared<RecordArgs>();
  CLI::App* rec = app.add_subcommand(
      "record",
      "Record tofpilot topics into an MCAP file (the layout of eProsima DDS Record & Replay: "
      "Foxglove and other MCAP tools open it). Every sample is stored as received: CDR payload "
      "with its encapsulation header, IDL schema, QoS in the channel metadata. Chunks are "
      "written and flushed at least every --chunk-age s, so after a crash (kill -9) everything "
      "but the last chunk is readable. Ctrl-C or --duration stops and closes the file.");
  dds::add_dds_options(rec, &ra->dds);
  rec->add_option("-o,--output", ra->output, "The MCAP file to write (replaced if it exists)")
      ->required();
  rec->add_option("--topics", ra->topics, "Only these topics (default: every tofpilot topic)")
      ->delimiter(',');
  rec->add_option("--drones", ra->drones, "Only these drone ids (default: all)")
      ->delimiter(',')
      ->check(CLI::Range(0, 65535));
  rec->add_option("--compression", ra->compression, "Chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  rec->add_option("--chunk-kib", ra->chunk_kib, "Chunk size before compression, KiB")
      ->check(CLI::Range(4, 65536))
      ->capture_default_str();
  rec->add_option("--chunk-age", ra->chunk_age_s,
                  "Write the open chunk once its first message is this many s old (what a crash "
                  "can lose)")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  rec->add_option("--duration", ra->duration_s, "Stop after this many s (0 = Ctrl-C)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  rec->add_option("--world", ra->world,
                  "The simulator world flown, stored in the metadata (tofpilot plot draws it)");
  rec->add_flag("--json", ra->json, "The final summary as one JSON object");
  rec->callback([ra, exit_code] { *exit_code = run_record(*ra); });
}

}  // namespace tofpilot::ground::cli
