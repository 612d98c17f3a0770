// SPDX-License-Identifier: Apache-2.0
// `tofpilot replay`: a recording back onto the topics, or through an avoidance core here
// (--into-avoid).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "avoid_replay.hpp"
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

int run_into_avoid(const ReplayArgs& a) {
  const std::optional<mcap::File> file = read_recording(a.input);
  if (!file) return kExitRuntime;
  const mcap::File& f = *file;
  print_problems(a.input, f.problems);
  IntoAvoidOptions o;
  o.service.params.max_vx_mps = a.vmax;
  o.service.params.default_height_m = a.cruise_height;
  o.service.steering = a.steering == "on";
  (void)avoid::parse_policy(a.policy, &o.service.policy);  // the option checked the name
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
    j["near_frames"] = r.near_frames;
    j["faster_near"] = r.faster_near;
    nlohmann::ordered_json faster = nlohmann::ordered_json::array();
    for (const FasterNear& n : r.faster_near_listed) {
      faster.push_back({{"drone_id", n.drone_id},
                        {"frame_seq", n.frame_seq},
                        {"stamp_ns", n.stamp_ns},
                        {"nearest_mm", n.nearest_mm},
                        {"nearest_row", n.nearest_row},
                        {"nearest_col", n.nearest_col},
                        {"ours_free_ahead_mm", n.ours_free_ahead_mm},
                        {"height_m", n.height_m},
                        {"recorded_vx_mps", n.recorded_vx_mps},
                        {"ours_vx_mps", n.ours_vx_mps}});
    }
    j["faster_near_listed"] = faster;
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
      std::cout << r.near_frames << " frames with a valid zone nearer than " << kNearMm
                << " mm: " << r.faster_near
                << " where ours commands more forward speed than the recorded decision\n";
      for (const FasterNear& n : r.faster_near_listed) {
        std::cout << "  drone " << n.drone_id << " frame " << n.frame_seq << " (t "
                  << fixed(static_cast<double>(n.stamp_ns) * 1e-9, 3) << " s): nearest "
                  << n.nearest_mm << " mm, recorded vx " << fixed(n.recorded_vx_mps, 3)
                  << " m/s, ours " << fixed(n.ours_vx_mps, 3) << " m/s\n";
      }
    }
  }
  if (!f.problems.empty()) return kExitRuntime;
  if (a.policy == "tofpilot") return r.faster_near == 0 ? 0 : kExitRuntime;
  return r.differing == 0 ? 0 : kExitRuntime;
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

}  // namespace

void add_replay_command(CLI::App& app, int* exit_code) {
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
  rep->add_option("--policy", pa->policy,
                  "--into-avoid: paper (exit 1 if a decision differs from the recorded one) or "
                  "tofpilot (its decisions differ by design: exit 1 if it commands more "
                  "forward speed than the recorded decision while a valid zone is nearer "
                  "than 0.5 m)")
      ->check(CLI::IsMember({"paper", "tofpilot"}))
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
}

}  // namespace tofpilot::ground::cli
