// SPDX-License-Identifier: Apache-2.0
// `tofpilot record`, `tofpilot replay`, `tofpilot inspect` (docs/recording.md).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "avoid_replay.hpp"
#include "dataset_import.hpp"

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/ground/commands.hpp"
#include "tofpilot/ground/recording.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"
#include "tofpilot/idl/cdr.hpp"

namespace tofpilot::ground::cli {
namespace {

using host::kExitRuntime;
using host::kExitUsage;

using Clock = std::chrono::steady_clock;

std::atomic<bool>& g_stop = host::stop_flag();  // SIGINT, SIGTERM

using host::fixed;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// ---- record --------------------------------------------------------------------------------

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
  nlohmann::ordered_json topics = nlohmann::ordered_json::object();
  for (const auto& [topic, c] : recorder->counts()) {
    received += c.received;
    written += c.written;
    filtered += c.filtered;
    topics[topic] = {{"received", c.received}, {"filtered", c.filtered}, {"written", c.written}};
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
    j["cpu_pct"] = wall > 0 ? 100.0 * cpu / wall : 0.0;
    j["topics"] = topics;
    std::cout << j.dump() << "\n";
  } else {
    for (const auto& [topic, c] : recorder->counts()) {
      if (c.received == 0) continue;
      std::cout << topic << ": " << c.written << " written"
                << (c.filtered > 0 ? ", " + std::to_string(c.filtered) + " other drones" : "")
                << "\n";
    }
    std::cout << "recorded " << st.messages << " messages in " << fixed(wall, 1) << " s into "
              << a.output << ": " << fixed(static_cast<double>(st.bytes_written) / 1e6, 2)
              << " MB, " << st.chunks << " chunks, " << lost << " lost\n";
  }
  return lost == 0 ? 0 : kExitRuntime;
}

// ---- replay --------------------------------------------------------------------------------

struct ReplayArgs {
  dds::DdsCliOptions dds;
  std::string input;
  double rate = 1.0;
  std::vector<std::string> topics;
  bool loop = false;
  double start_s = -1;
  double end_s = -1;
  double wait_s = 3.0;
  double settle_s = 1.0;
  bool json = false;
  bool into_avoid = false;
  std::string policy = "paper";
  float vmax = 1.0F;
  float cruise_height = 0.6F;
  std::string steering = "on";
  std::vector<int> drones;
  std::size_t list = 20;
};

void print_problems(const std::string& file, const std::vector<mcap::Problem>& problems) {
  for (const mcap::Problem& p : problems) {
    std::cerr << file << ": offset " << p.offset << ": " << p.what << "\n";
  }
}

int run_into_avoid(const ReplayArgs& a) {
  mcap::File f;
  try {
    f = mcap::File::read(a.input);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  print_problems(a.input, f.problems);
  IntoAvoidOptions o;
  o.service.params.max_vx_mps = a.vmax;
  o.service.params.default_height_m = a.cruise_height;
  o.service.steering = a.steering == "on";
  for (const int d : a.drones) o.drones.insert(static_cast<std::uint16_t>(d));
  o.max_listed = a.list;
  IntoAvoidReport r;
  try {
    r = replay_into_avoid(f, o);
  } catch (const RecordingError& e) {
    std::cerr << "error: " << a.input << ": " << e.what() << "\n";
    return kExitRuntime;
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.input;
    j["policy"] = a.policy;
    j["golden"] = r.golden;
    j["frames"] = r.frames;
    j["recorded_decisions"] = r.recorded_decisions;
    j["our_decisions"] = r.our_decisions;
    j["compared"] = r.compared;
    j["matching"] = r.matching;
    j["differing"] = r.differing;
    j["field_counts"] = r.field_counts;
    nlohmann::ordered_json listed = nlohmann::ordered_json::array();
    for (const FrameDiff& d : r.listed) {
      nlohmann::ordered_json e;
      e["drone_id"] = d.drone_id;
      e["frame_seq"] = d.frame_seq;
      e["stamp_ns"] = d.stamp_ns;
      e["what"] = d.what;
      for (const FieldDiff& fd : d.fields) e["fields"][fd.field] = {fd.recorded, fd.ours};
      listed.push_back(e);
    }
    j["listed"] = listed;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "into avoid (policy " << a.policy << ", vmax " << fixed(a.vmax, 2)
              << " m/s, cruise " << fixed(a.cruise_height, 2) << " m, steering " << a.steering
              << "): " << r.frames << " frames, " << r.our_decisions << " decisions of ours, "
              << r.recorded_decisions << " recorded"
              << (r.golden ? " (golden: compared on the golden files' columns)" : "") << "\n";
    if (r.recorded_decisions == 0) {
      std::cout << "no recorded decisions (tofpilot/decision) to compare with\n";
    } else {
      std::cout << r.compared << " compared: " << r.matching << " match, " << r.differing
                << " differ\n";
      for (const auto& [field, n] : r.field_counts)
        std::cout << "  " << field << ": " << n << " frames\n";
      for (const FrameDiff& d : r.listed) {
        std::cout << "  drone " << d.drone_id << " frame " << d.frame_seq << " (t "
                  << fixed(static_cast<double>(d.stamp_ns) * 1e-9, 3) << " s): " << d.what;
        for (const FieldDiff& fd : d.fields) {
          std::cout << "; " << fd.field << " recorded " << fd.recorded << " ours " << fd.ours;
        }
        std::cout << "\n";
      }
      if (r.differing > r.listed.size()) {
        std::cout << "  (" << r.differing - r.listed.size() << " more; --list N shows more)\n";
      }
    }
  }
  return r.differing == 0 && f.problems.empty() ? 0 : kExitRuntime;
}

// ---- import-dataset --------------------------------------------------------------------------

struct ImportArgs {
  std::string record;
  std::string output;
  int drone_id = 1;
  std::string flight_mode = "always";
  float battery_v = 3.7F;
  std::string golden;
  std::string compression = "zstd";
};

int run_import(const ImportArgs& a) {
  DatasetImportOptions o;
  o.record = a.record;
  o.output = a.output;
  o.drone_id = static_cast<std::uint16_t>(a.drone_id);
  o.always_flying = a.flight_mode == "always";
  o.battery_v = a.battery_v;
  o.golden = a.golden;
  o.compression = mcap::parse_compression(a.compression).value_or(mcap::Compression::kZstd);
  DatasetImportReport r;
  try {
    r = import_dataset(o);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  std::uint64_t total = 0;
  for (const auto& [topic, n] : r.messages) {
    std::cout << topic << ": " << n << "\n";
    total += n;
  }
  std::cout << "imported " << total << " messages (" << fixed(r.duration_s, 1) << " s) into "
            << a.output
            << (r.golden.empty() ? "; no golden decisions found"
                                 : "; golden decisions from " + r.golden.string())
            << "\n";
  return 0;
}

int run_replay(const ReplayArgs& a) {
  if (a.into_avoid) return run_into_avoid(a);
  ReplayOptions o;
  o.path = a.input;
  o.rate = a.rate;
  o.topics = a.topics;
  o.loop = a.loop;
  if (a.start_s >= 0) o.start_s = a.start_s;
  if (a.end_s >= 0) o.end_s = a.end_s;
  o.wait_for_subscribers = std::chrono::milliseconds(static_cast<std::int64_t>(a.wait_s * 1000));
  o.settle = std::chrono::milliseconds(static_cast<std::int64_t>(a.settle_s * 1000));
  o.participant = a.dds.participant_config("tofpilot replay");
  host::catch_stop_signals();
  o.stop = &g_stop;
  o.log = [](const std::string& line) { std::cerr << line << "\n"; };
  ReplayReport r;
  try {
    r = replay(o);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  print_problems(a.input, r.file_problems);
  if (r.messages_lost_in_file > 0) {
    std::cerr << a.input << ": " << r.messages_lost_in_file
              << " messages the file's summary counts could not be read\n";
  }
  for (const std::string& s : r.skipped_channels) std::cerr << a.input << ": " << s << "\n";
  std::uint64_t published = 0;
  for (const auto& [topic, n] : r.published) {
    published += n;
    const std::uint64_t bad = r.rejected.count(topic) != 0 ? r.rejected.at(topic) : 0;
    if (a.json) continue;
    std::cout << topic << ": " << n << " published"
              << (bad > 0 ? ", " + std::to_string(bad) + " malformed payloads not sent" : "")
              << "\n";
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.input;
    j["published"] = r.published;
    j["rejected"] = r.rejected;
    j["skipped"] = r.skipped_channels;
    j["problems"] = r.file_problems.size();
    j["duration_s"] = r.duration_s;
    j["loops"] = r.loops;
    j["complete"] = r.complete();
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "replayed " << published << " messages in " << fixed(r.duration_s, 1) << " s"
              << (r.loops > 1 ? " (" + std::to_string(r.loops) + " loops)" : "")
              << (r.complete() ? "" : "; the file or its channels had problems (above)") << "\n";
  }
  return r.complete() ? 0 : kExitRuntime;
}

// ---- inspect -------------------------------------------------------------------------------

struct InspectArgs {
  std::string input;
  bool json = false;
};

std::string iso_time(std::uint64_t ns) {
  const auto secs = static_cast<std::time_t>(ns / 1'000'000'000ULL);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[80];
  std::snprintf(out, sizeof out, "%s.%03uZ", buf,
                static_cast<unsigned>((ns / 1'000'000ULL) % 1000ULL));
  return out;
}

int run_inspect(const InspectArgs& a) {
  mcap::File f;
  try {
    f = mcap::File::read(a.input);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  struct Stats {
    std::uint64_t count = 0;
    std::uint64_t bad = 0;
    std::uint64_t first = UINT64_MAX;
    std::uint64_t last = 0;
    std::map<std::uint16_t, std::vector<std::uint64_t>> times;  // per drone
  };
  std::map<std::uint16_t, Stats> per_channel;
  std::map<std::uint16_t, std::optional<idl::MessageKind>> kinds;  // looked up once per channel
  for (const auto& [id, ch] : f.channels) kinds[id] = kind_of_channel(f, ch);
  std::uint64_t first = UINT64_MAX;
  std::uint64_t last = 0;
  for (const mcap::Message& m : f.messages) {
    Stats& s = per_channel[m.channel_id];
    ++s.count;
    s.first = std::min(s.first, m.log_time_ns);
    s.last = std::max(s.last, m.log_time_ns);
    first = std::min(first, m.log_time_ns);
    last = std::max(last, m.log_time_ns);
    const auto& kind = kinds.at(m.channel_id);
    if (kind && !idl::cdr::check(*kind, m.data).ok()) ++s.bad;
    s.times[idl::cdr::peek_drone_id(m.data).value_or(0xFFFF)].push_back(m.log_time_ns);
  }
  const double duration = f.messages.empty() ? 0.0 : static_cast<double>(last - first) * 1e-9;
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (const auto& [id, ch] : f.channels) {
    const Stats& s = per_channel[id];
    const mcap::Schema* schema = f.schema_of(ch);
    double max_gap = 0;
    std::uint64_t gaps = 0;
    for (auto [drone, times] : s.times) {
      std::sort(times.begin(), times.end());
      std::vector<double> d;
      for (std::size_t i = 1; i < times.size(); ++i) {
        d.push_back(static_cast<double>(times[i] - times[i - 1]) * 1e-9);
      }
      if (d.empty()) continue;
      std::vector<double> sorted = d;
      std::nth_element(sorted.begin(),
                       sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                       sorted.end());
      const double median = sorted[sorted.size() / 2];
      for (const double g : d) {
        max_gap = std::max(max_gap, g);
        if (g > 3.0 * median && g > 0.05) ++gaps;  // a missing sample or more
      }
    }
    const double span = s.count > 1 ? static_cast<double>(s.last - s.first) * 1e-9 : 0.0;
    nlohmann::ordered_json c;
    c["id"] = id;
    c["topic"] = ch.topic;
    c["type"] = schema != nullptr ? schema->name : "";
    c["schema_encoding"] = schema != nullptr ? schema->encoding : "";
    c["message_encoding"] = ch.message_encoding;
    c["count"] = s.count;
    c["drones"] = s.times.size();
    c["rate_hz"] = span > 0 ? static_cast<double>(s.count - 1) / span : 0.0;
    c["max_gap_s"] = max_gap;
    c["gaps"] = gaps;
    c["malformed"] = s.bad;
    c["qos"] = std::string(idl::to_string(replay_qos(ch)));
    channels.push_back(c);
  }
  std::string compression;
  for (const auto& [name, n] : f.chunk_compressions) {
    compression += (compression.empty() ? "" : ", ") + std::to_string(n) + " " +
                   (name.empty() ? std::string("uncompressed") : name);
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.input;
    j["size_bytes"] = f.size_bytes;
    j["profile"] = f.profile;
    j["library"] = f.library;
    j["closed"] = f.has_summary;
    j["chunks"] = f.chunks;
    j["chunks_lost"] = f.chunks_lost;
    j["messages"] = f.messages.size();
    j["messages_lost"] = f.messages_lost();
    j["start_ns"] = f.messages.empty() ? 0 : first;
    j["duration_s"] = duration;
    j["channels"] = channels;
    j["metadata"] = f.metadata;
    nlohmann::ordered_json problems = nlohmann::ordered_json::array();
    for (const mcap::Problem& p : f.problems)
      problems.push_back({{"offset", p.offset}, {"what", p.what}});
    j["problems"] = problems;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "file:      " << a.input << " ("
              << fixed(static_cast<double>(f.size_bytes) / 1e6, 2) << " MB, library '" << f.library
              << "', profile '" << f.profile << "')\n";
    std::cout << "chunks:    " << f.chunks << (compression.empty() ? "" : " (" + compression + ")")
              << (f.chunks_lost > 0 ? ", " + std::to_string(f.chunks_lost) + " unreadable" : "")
              << "\n";
    std::cout << "closed:    "
              << (f.has_summary ? "yes (summary and footer)" : "no (no summary: not closed)")
              << "\n";
    if (!f.messages.empty()) {
      std::cout << "start:     " << iso_time(first) << "\n";
    }
    std::cout << "duration:  " << fixed(duration, 3) << " s\n";
    std::cout << "messages:  " << f.messages.size()
              << (f.messages_lost() > 0 ? " (" + std::to_string(f.messages_lost()) + " lost)" : "")
              << "\n";
    for (const auto& [name, meta] : f.metadata) {
      std::cout << "metadata:  " << name << ":";
      for (const auto& [k, v] : meta) std::cout << " " << k << "=" << v;
      std::cout << "\n";
    }
    std::printf("\n%-18s %-34s %8s %7s %9s %10s %5s %s\n", "topic", "type", "count", "drones",
                "rate Hz", "max gap s", "gaps", "qos");
    for (const auto& c : channels) {
      std::printf(
          "%-18s %-34s %8llu %7llu %9.2f %10.3f %5llu %s%s\n",
          c["topic"].get<std::string>().c_str(), c["type"].get<std::string>().c_str(),
          static_cast<unsigned long long>(c["count"].get<std::uint64_t>()),
          static_cast<unsigned long long>(c["drones"].get<std::uint64_t>()),
          c["rate_hz"].get<double>(), c["max_gap_s"].get<double>(),
          static_cast<unsigned long long>(c["gaps"].get<std::uint64_t>()),
          c["qos"].get<std::string>().c_str(),
          c["malformed"].get<std::uint64_t>() > 0
              ? ("  " + std::to_string(c["malformed"].get<std::uint64_t>()) + " malformed").c_str()
              : "");
    }
    std::fflush(stdout);
    std::cout << (f.problems.empty() ? "\nproblems:  none\n" : "\nproblems:\n");
    for (const mcap::Problem& p : f.problems)
      std::cout << "  offset " << p.offset << ": " << p.what << "\n";
  }
  return f.problems.empty() ? 0 : kExitRuntime;
}

}  // namespace

void add_recording_commands(CLI::App& app, int* exit_code) {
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

  auto pa = std::make_shared<ReplayArgs>();
  CLI::App* rep = app.add_subcommand(
      "replay",
      "Republish an MCAP recording (ours, eProsima's, or any file with `cdr` channels of "
      "tofpilot types) with its original timing, scaled by --rate, and each channel's QoS. "
      "Channels of other types are skipped and named; a damaged file is replayed as far as it "
      "is intact and the exit status is 1.");
  dds::add_dds_options(rep, &pa->dds);
  rep->add_option("file", pa->input, "The MCAP file")->required()->check(CLI::ExistingFile);
  rep->add_option("--rate", pa->rate, "Speed: 2 = twice as fast; 0 = as fast as possible")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  rep->add_option("--topics", pa->topics, "Only these topics (default: all)")->delimiter(',');
  rep->add_flag("--loop", pa->loop, "Start again at the end, until Ctrl-C");
  rep->add_option("--start", pa->start_s, "Skip the first S seconds of the recording")
      ->check(CLI::Range(0.0, 1e9));
  rep->add_option("--end", pa->end_s, "Stop at S seconds into the recording")
      ->check(CLI::Range(0.0, 1e9));
  rep->add_option("--wait", pa->wait_s,
                  "Wait up to S seconds for a first subscriber before publishing (volatile "
                  "topics drop what nobody is matched to receive)")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  rep->add_option("--settle", pa->settle_s,
                  "Then S more seconds: the subscriber's side of discovery may finish up to one "
                  "participant announcement (1 s) later, and it drops samples until then")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  rep->add_flag("--json", pa->json, "The final report as one JSON object");
  rep->add_flag("--into-avoid", pa->into_avoid,
                "No DDS: run the recorded depth frames (with the recorded states and the "
                "ground's commands) through an avoidance core here and compare its decisions "
                "with the recorded tofpilot/decision frame by frame; exit 1 if any differ");
  rep->add_option("--policy", pa->policy, "--into-avoid: the policy")
      ->check(CLI::IsMember({"paper"}))
      ->capture_default_str();
  rep->add_option("--vmax", pa->vmax, "--into-avoid: maximum forward speed, m/s")
      ->check(CLI::Range(0.05F, 5.0F))
      ->capture_default_str();
  rep->add_option("--cruise-height", pa->cruise_height, "--into-avoid: cruise height, m")
      ->check(CLI::Range(0.2F, 1.2F))
      ->capture_default_str();
  rep->add_option("--steering", pa->steering, "--into-avoid: on, or off (yaw rate 0)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  rep->add_option("--drones", pa->drones, "--into-avoid: only these drone ids")
      ->delimiter(',')
      ->check(CLI::Range(0, 65535));
  rep->add_option("--list", pa->list, "--into-avoid: differing frames listed in full")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  rep->callback([pa, exit_code] {
    if (pa->start_s >= 0 && pa->end_s >= 0 && pa->end_s < pa->start_s) {
      std::cerr << "error: --end " << pa->end_s << " is before --start " << pa->start_s << "\n";
      *exit_code = kExitUsage;
      return;
    }
    *exit_code = run_replay(*pa);
  });

  auto da = std::make_shared<ImportArgs>();
  CLI::App* imp = app.add_subcommand(
      "import-dataset",
      "Convert one record of the Matrix ToF flight dataset (a folder with state_ToF.csv, "
      "state_Crazyflie_group00/01.csv, state_Vicon.csv) into an MCAP recording of tofpilot "
      "topics: tofpilot/depth, tofpilot/state, tofpilot/truth (Vicon), and tofpilot/decision "
      "from the golden files when they are found beside the dataset. Replayed into "
      "`tofpilot avoid`, or with `tofpilot replay --into-avoid`, it reproduces the golden "
      "decisions frame for frame.");
  imp->add_option("record", da->record,
                  "The record's folder, e.g. ../shared/datasets/matrix_tof/Object/O4")
      ->required();
  imp->add_option("-o,--output", da->output, "The MCAP file to write")->required();
  imp->add_option("--drone-id", da->drone_id, "drone_id of every message")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  imp->add_option("--flight-mode", da->flight_mode,
                  "always: every state says flying (as the golden files assume, so avoid decides "
                  "on every frame); height: landed below 0.2 m")
      ->check(CLI::IsMember({"always", "height"}))
      ->capture_default_str();
  imp->add_option("--battery-v", da->battery_v,
                  "Battery voltage written in every state (the dataset has no battery log)")
      ->check(CLI::Range(3.0F, 4.4F))
      ->capture_default_str();
  imp->add_option("--golden", da->golden,
                  "The golden decisions CSV (default: ../matrix_tof_golden/<Group>/<Record>.csv "
                  "beside the dataset, if there; '-' = none)");
  imp->add_option("--compression", da->compression, "Chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  imp->callback([da, exit_code] { *exit_code = run_import(*da); });

  auto ia = std::make_shared<InspectArgs>();
  CLI::App* ins = app.add_subcommand(
      "inspect",
      "Summarise an MCAP file: size, chunks, whether it was closed, duration, and per channel "
      "the topic, type, message count, drones, rate, largest gap and gaps (intervals over 3x "
      "the median), QoS; then every problem with its byte offset. Exit status 1 if the file "
      "has problems.");
  ins->add_option("file", ia->input, "The MCAP file")->required()->check(CLI::ExistingFile);
  ins->add_flag("--json", ia->json, "Everything as one JSON object");
  ins->callback([ia, exit_code] { *exit_code = run_inspect(*ia); });
}

}  // namespace tofpilot::ground::cli
