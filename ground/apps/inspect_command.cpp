// SPDX-License-Identifier: Apache-2.0
// `tofpilot inspect`: what an MCAP file holds, per channel, and its problems.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "recording_cli.hpp"

#include "tofpilot/ground/recording.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/idl/cdr.hpp"

namespace tofpilot::ground::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;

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

/// One channel's messages: count, time span, payloads that do not decode, times per drone.
struct ChannelStats {
  std::uint64_t count = 0;
  std::uint64_t bad = 0;
  std::uint64_t first = UINT64_MAX;
  std::uint64_t last = 0;
  std::map<std::uint16_t, std::vector<std::uint64_t>> times;  // per drone
  /// Gaps in the writers' sequence numbers, per drone, in file order: samples that never
  /// reached the recorder (not for commands, whose senders number their own way). The file
  /// keeps no writer identities: two writers of one drone interleaved (a second simulator, a
  /// spoofer) count as gaps here; `record` counts per writer and is exact.
  std::uint64_t missed = 0;
  std::map<std::uint16_t, std::uint32_t> last_seq;  // per drone
};

struct FileStats {
  std::map<std::uint16_t, ChannelStats> channels;
  std::uint64_t first = UINT64_MAX;
  std::uint64_t last = 0;
};

FileStats collect(const mcap::File& f) {
  FileStats out;
  std::map<std::uint16_t, std::optional<idl::MessageKind>> kinds;  // looked up once per channel
  for (const auto& [id, ch] : f.channels) kinds[id] = kind_of_channel(f, ch);
  for (const mcap::Message& m : f.messages) {
    ChannelStats& s = out.channels[m.channel_id];
    ++s.count;
    s.first = std::min(s.first, m.log_time_ns);
    s.last = std::max(s.last, m.log_time_ns);
    out.first = std::min(out.first, m.log_time_ns);
    out.last = std::max(out.last, m.log_time_ns);
    const auto& kind = kinds.at(m.channel_id);
    if (kind && !idl::cdr::check(*kind, m.data).ok()) ++s.bad;
    const std::uint16_t drone = idl::cdr::peek_drone_id(m.data).value_or(0xFFFF);
    s.times[drone].push_back(m.log_time_ns);
    if (kind && *kind != idl::MessageKind::kCommand) {
      if (const auto seq = idl::cdr::peek_sequence(*kind, m.data)) {
        const auto [it, first] = s.last_seq.try_emplace(drone, *seq);
        if (!first) {
          // Modular, across the 2^32 wrap; a step back is a restarted writer.
          const std::uint32_t step = *seq - it->second;
          if (step > 1 && step < 0x80000000u) s.missed += step - 1;
          it->second = *seq;
        }
      }
    }
  }
  return out;
}

/// The largest gap between two messages of one drone, and the gaps: intervals over 3x that
/// drone's median interval (and over 50 ms), a missing sample or more.
std::pair<double, std::uint64_t> gaps_of(const ChannelStats& s) {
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
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (const double g : d) {
      max_gap = std::max(max_gap, g);
      if (g > 3.0 * median && g > 0.05) ++gaps;
    }
  }
  return {max_gap, gaps};
}

nlohmann::ordered_json channels_json(const mcap::File& f, FileStats& stats) {
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (const auto& [id, ch] : f.channels) {
    const ChannelStats& s = stats.channels[id];
    const mcap::Schema* schema = f.schema_of(ch);
    const auto [max_gap, gaps] = gaps_of(s);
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
    c["missed"] = s.missed;
    c["malformed"] = s.bad;
    c["qos"] = std::string(idl::to_string(replay_qos(ch)));
    channels.push_back(c);
  }
  return channels;
}

void print_json(const std::string& input, const mcap::File& f, const FileStats& stats,
                double duration, const nlohmann::ordered_json& channels) {
  nlohmann::ordered_json j;
  j["file"] = input;
  j["size_bytes"] = f.size_bytes;
  j["profile"] = f.profile;
  j["library"] = f.library;
  j["closed"] = f.has_summary;
  j["chunks"] = f.chunks;
  j["chunks_lost"] = f.chunks_lost;
  j["messages"] = f.messages.size();
  j["messages_lost"] = f.messages_lost();
  j["start_ns"] = f.messages.empty() ? 0 : stats.first;
  j["duration_s"] = duration;
  j["channels"] = channels;
  j["metadata"] = f.metadata;
  nlohmann::ordered_json problems = nlohmann::ordered_json::array();
  for (const mcap::Problem& p : f.problems) {
    problems.push_back({{"offset", p.offset}, {"what", p.what}});
  }
  j["problems"] = problems;
  std::cout << j.dump(2) << "\n";
}

void print_text(const std::string& input, const mcap::File& f, const FileStats& stats,
                double duration, const nlohmann::ordered_json& channels) {
  std::string compression;
  for (const auto& [name, n] : f.chunk_compressions) {
    compression += (compression.empty() ? "" : ", ") + std::to_string(n) + " " +
                   (name.empty() ? std::string("uncompressed") : name);
  }
  std::cout << "file:      " << input << " (" << fixed(static_cast<double>(f.size_bytes) / 1e6, 2)
            << " MB, library '" << f.library << "', profile '" << f.profile << "')\n";
  std::cout << "chunks:    " << f.chunks << (compression.empty() ? "" : " (" + compression + ")")
            << (f.chunks_lost > 0 ? ", " + std::to_string(f.chunks_lost) + " unreadable" : "")
            << "\n";
  std::cout << "closed:    "
            << (f.has_summary ? "yes (summary and footer)" : "no (no summary: not closed)") << "\n";
  if (!f.messages.empty()) std::cout << "start:     " << iso_time(stats.first) << "\n";
  std::cout << "duration:  " << fixed(duration, 3) << " s\n";
  std::cout << "messages:  " << f.messages.size()
            << (f.messages_lost() > 0 ? " (" + std::to_string(f.messages_lost()) + " lost)" : "")
            << "\n";
  for (const auto& [name, meta] : f.metadata) {
    std::cout << "metadata:  " << name << ":";
    for (const auto& [k, v] : meta) std::cout << " " << k << "=" << v;
    std::cout << "\n";
  }
  std::printf("\n%-18s %-34s %8s %7s %9s %10s %5s %7s %s\n", "topic", "type", "count", "drones",
              "rate Hz", "max gap s", "gaps", "missed", "qos");
  for (const auto& c : channels) {
    const auto malformed = c["malformed"].get<std::uint64_t>();
    std::printf("%-18s %-34s %8llu %7llu %9.2f %10.3f %5llu %7llu %s%s\n",
                c["topic"].get<std::string>().c_str(), c["type"].get<std::string>().c_str(),
                static_cast<unsigned long long>(c["count"].get<std::uint64_t>()),
                static_cast<unsigned long long>(c["drones"].get<std::uint64_t>()),
                c["rate_hz"].get<double>(), c["max_gap_s"].get<double>(),
                static_cast<unsigned long long>(c["gaps"].get<std::uint64_t>()),
                static_cast<unsigned long long>(c["missed"].get<std::uint64_t>()),
                c["qos"].get<std::string>().c_str(),
                malformed > 0 ? ("  " + std::to_string(malformed) + " malformed").c_str() : "");
  }
  std::fflush(stdout);
  std::cout << (f.problems.empty() ? "\nproblems:  none\n" : "\nproblems:\n");
  for (const mcap::Problem& p : f.problems) {
    std::cout << "  offset " << p.offset << ": " << p.what << "\n";
  }
}

int run_inspect(const InspectArgs& a) {
  const std::optional<mcap::File> file = read_recording(a.input);
  if (!file) return kExitRuntime;
  const mcap::File& f = *file;
  FileStats stats = collect(f);
  const double duration =
      f.messages.empty() ? 0.0 : static_cast<double>(stats.last - stats.first) * 1e-9;
  const nlohmann::ordered_json channels = channels_json(f, stats);
  if (a.json) {
    print_json(a.input, f, stats, duration, channels);
  } else {
    print_text(a.input, f, stats, duration, channels);
  }
  return f.problems.empty() ? 0 : kExitRuntime;
}

}  // namespace

void add_inspect_command(CLI::App& app, int* exit_code) {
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
