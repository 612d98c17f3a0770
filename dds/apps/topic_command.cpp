// SPDX-License-Identifier: Apache-2.0
// `tofpilot topic ...`, modelled on `ros2 topic`.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include <CLI/CLI.hpp>

#include "message_json.hpp"

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/dds/commands.hpp"
#include "tofpilot/dds/participant.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/signals.hpp"

namespace tofpilot::dds::cli {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::atomic<bool>& g_stop = host::stop_flag();  // SIGINT, SIGTERM

using CommonOptions = DdsCliOptions;

void add_common(CLI::App* cmd, CommonOptions* o) { add_dds_options(cmd, o); }

std::unique_ptr<Participant> make_participant(const CommonOptions& o, const char* role) {
  return Participant::create(o.participant_config(std::string("tofpilot topic ") + role));
}

idl::TopicInfo resolve_topic(const std::string& name) {
  if (const auto t = idl::find_topic(name)) return *t;
  std::string known;
  for (const auto& t : idl::kTopics) known += "\n  " + std::string(t.name);
  throw CLI::ValidationError("topic", "unknown topic '" + name + "'; tofpilot topics:" + known);
}

// ---- list -----------------------------------------------------------------------------------

struct ListOptions {
  CommonOptions common;
  double wait_s = 2.0;
  bool all = false;
};

int run_list(const ListOptions& o) {
  auto participant = make_participant(o.common, "list");
  host::catch_stop_signals();
  // Discovery takes a moment; there is no daemon to ask (unlike ros2).
  const auto end = Clock::now() + std::chrono::duration<double>(o.wait_s);
  while (Clock::now() < end && !g_stop) std::this_thread::sleep_for(50ms);
  struct Row {
    std::string type;
    std::map<std::string, int> writers;  // vendor -> count
    std::map<std::string, int> readers;
  };
  std::map<std::string, Row> rows;
  for (const auto& e : participant->discovered_endpoints()) {
    if (!o.all && !idl::find_topic(e.topic)) continue;
    Row& r = rows[e.topic];
    r.type = e.type_name;
    ++(e.is_writer ? r.writers : r.readers)[e.vendor];
  }
  const auto describe = [](const std::map<std::string, int>& m, const char* what) {
    int n = 0;
    std::string vendors;
    for (const auto& [v, c] : m) {
      n += c;
      vendors += (vendors.empty() ? "" : ", ") + v + (c > 1 ? " x" + std::to_string(c) : "");
    }
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s") +
           (vendors.empty() ? "" : " (" + vendors + ")");
  };
  for (const auto& [topic, r] : rows) {
    std::cout << topic << " [" << r.type << "]  " << describe(r.writers, "writer") << ", "
              << describe(r.readers, "reader") << "\n";
  }
  if (rows.empty()) {
    std::cerr << "tofpilot topic list: no " << (o.all ? "" : "tofpilot ")
              << "topics seen on domain " << o.common.domain << " within " << o.wait_s << " s ("
              << o.common.network << ")\n";
  }
  return 0;
}

// ---- echo -----------------------------------------------------------------------------------

struct EchoOptions {
  CommonOptions common;
  std::string topic;
  std::optional<std::uint16_t> drone;
  bool once = false;
  bool json = false;
  double timeout_s = 0;
};

int run_echo(const EchoOptions& o) {
  const idl::TopicInfo t = resolve_topic(o.topic);
  auto participant = make_participant(o.common, "echo");
  host::catch_stop_signals();
  return with_message_type(t.kind, [&]<typename Msg>() {
    auto reader = participant->create_reader<Msg>(
        {.topic = std::string(t.name), .drone = o.drone, .qos = {}});
    const auto start = Clock::now();
    std::vector<Msg> batch;
    std::size_t printed = 0;
    while (!g_stop) {
      if (o.timeout_s > 0 && printed == 0 &&
          Clock::now() - start > std::chrono::duration<double>(o.timeout_s)) {
        std::cerr << "tofpilot topic echo: nothing on '" << t.name << "' within " << o.timeout_s
                  << " s\n";
        return host::kExitRuntime;
      }
      reader->wait(100ms);
      batch.clear();
      reader->take(&batch);
      for (const Msg& m : batch) {
        const auto j = to_json(m);
        if (o.json) {
          std::cout << j.dump() << "\n";
        } else {
          std::cout << to_text(j) << "---\n";
        }
        std::cout.flush();
        ++printed;
        if (o.once) return 0;
      }
    }
    return 0;
  });
}

// ---- hz -------------------------------------------------------------------------------------

struct HzOptions {
  CommonOptions common;
  std::string topic;
  std::optional<std::uint16_t> drone;
  std::size_t window = 1000;
  double duration_s = 0;
};

int run_hz(const HzOptions& o) {
  const idl::TopicInfo t = resolve_topic(o.topic);
  auto participant = make_participant(o.common, "hz");
  host::catch_stop_signals();
  return with_message_type(t.kind, [&]<typename Msg>() {
    auto reader = participant->create_reader<Msg>(
        {.topic = std::string(t.name), .drone = o.drone, .qos = {}});
    std::mutex mutex;
    std::deque<Clock::time_point> arrivals;
    reader->on_sample([&](const Msg&) {
      std::lock_guard<std::mutex> lock(mutex);
      arrivals.push_back(Clock::now());
      while (arrivals.size() > o.window + 1) arrivals.pop_front();
    });
    const auto start = Clock::now();
    auto next = start + 1s;
    while (!g_stop) {
      std::this_thread::sleep_until(std::min(next, Clock::now() + 100ms));
      if (Clock::now() < next) continue;
      next += 1s;
      std::vector<double> gaps;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (std::size_t i = 1; i < arrivals.size(); ++i) {
          gaps.push_back(std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count());
        }
      }
      if (gaps.empty()) {
        std::cout << "no new messages\n";
      } else {
        double sum = 0;
        for (const double g : gaps) sum += g;
        const double mean = sum / static_cast<double>(gaps.size());
        double var = 0;
        for (const double g : gaps) var += (g - mean) * (g - mean);
        const auto [mn, mx] = std::minmax_element(gaps.begin(), gaps.end());
        std::printf("average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %zu\n",
                    1.0 / mean, *mn, *mx, std::sqrt(var / static_cast<double>(gaps.size())),
                    gaps.size() + 1);
      }
      std::cout.flush();
      if (o.duration_s > 0 && Clock::now() - start >= std::chrono::duration<double>(o.duration_s)) {
        break;
      }
    }
    reader->on_sample(nullptr);
    return 0;
  });
}

// ---- pub ------------------------------------------------------------------------------------

struct PubOptions {
  CommonOptions common;
  std::string topic;
  std::string values;
  std::optional<std::uint16_t> drone;
  double rate_hz = 1.0;
  bool once = false;
  std::optional<std::size_t> times;  ///< unset: until Ctrl-C
  bool as_ground = false;
  double wait_matching_s = 2.0;
};

int run_pub(const PubOptions& o) {
  const idl::TopicInfo t = resolve_topic(o.topic);
  return with_message_type(t.kind, [&]<typename Msg>() {
    Msg msg{};
    // docs/topics.md: tools command as source 3 unless told otherwise.
    if constexpr (std::is_same_v<Msg, idl::Command>) msg.source_id = idl::command_source::kTool;
    try {
      from_text(o.values, &msg);
    } catch (const MessageInputError& e) {
      std::cerr << "tofpilot topic pub: " << t.type_name << ": " << e.what() << "\n";
      return host::kExitUsage;
    }
    if (o.drone) msg.drone_id = *o.drone;
    if constexpr (std::is_same_v<Msg, idl::Command>) {
      // Nothing authenticates source_id (DDS Security does): a tool says it plays the ground.
      if (!o.as_ground && (msg.source_id == idl::command_source::kGround ||
                           msg.mode == idl::CommandMode::kResetEmergencyStop)) {
        std::cerr << "tofpilot topic pub: source_id 0 and reset_estop are the ground station's; "
                     "pass --as-ground to publish as it (tofpilot ground reset does it on "
                     "purpose)\n";
        return host::kExitUsage;
      }
    }
    if (const auto v = validate(msg); !v.ok()) {
      std::cerr << "tofpilot topic pub: the " << t.type_name << " is invalid ("
                << to_string(v.error()) << "); see docs/topics.md#validation\n";
      return host::kExitUsage;
    }
    auto participant = make_participant(o.common, "pub");
    host::catch_stop_signals();
    auto writer = participant->create_writer<Msg>({.topic = std::string(t.name), .qos = {}});
    // Volatile topics drop what is written before a reader matched: give discovery a moment.
    const auto wait_end = Clock::now() + std::chrono::duration<double>(o.wait_matching_s);
    while (writer->status().matched == 0 && Clock::now() < wait_end && !g_stop) {
      std::this_thread::sleep_for(10ms);
    }
    const std::size_t total = o.once ? 1 : o.times.value_or(0);          // 0: until stopped
    const auto period = std::chrono::duration<double>(1.0 / o.rate_hz);  // checked > 0
    auto next = Clock::now();
    for (std::size_t n = 0; (total == 0 || n < total) && !g_stop; ++n) {
      if (!writer->write(msg)) {
        std::cerr << "tofpilot topic pub: write failed\n";
        return host::kExitRuntime;
      }
      std::cout << "publishing #" << n + 1 << ": " << to_json(msg).dump() << "\n";
      std::cout.flush();
      if constexpr (requires { msg.seq; }) {
        ++msg.seq;  // consecutive samples, like a real publisher
      } else {
        ++msg.frame_seq;
      }
      next += std::chrono::duration_cast<Clock::duration>(period);
      if (total == 0 || n + 1 < total) {
        while (Clock::now() < next && !g_stop)
          std::this_thread::sleep_until(std::min(next, Clock::now() + 100ms));
      }
    }
    // Reliable samples need a moment to be acknowledged before the participant goes away.
    std::this_thread::sleep_for(200ms);
    return 0;
  });
}

// ---- wiring -------------------------------------------------------------------------------------

template <typename F>
void guarded(int* exit_code, const char* what, F&& f) {
  try {
    *exit_code = f();
  } catch (const DdsError& e) {
    std::cerr << "tofpilot topic " << what << ": " << e.what() << "\n";
    *exit_code = host::kExitRuntime;
  }
}

}  // namespace

void add_commands(CLI::App& app, int* exit_code) {
  CLI::App* topic =
      app.add_subcommand("topic", "Inspect and publish tofpilot DDS topics (like 'ros2 topic')");
  topic->require_subcommand(1);
  std::string names;
  for (const auto& t : idl::kTopics) {
    names += "  " + std::string(t.name) + "  (" + std::string(t.type_name) + ", " +
             std::string(idl::to_string(t.qos)) + ")\n";
  }
  topic->footer("Topics:\n" + names +
                "All traffic stays on 127.0.0.1 unless --network lan is given.");

  auto list = std::make_shared<ListOptions>();
  CLI::App* l = topic->add_subcommand(
      "list", "Topics seen on the domain, with their types and the vendors of their endpoints");
  l->add_option("--wait", list->wait_s, "Seconds of discovery before printing")->default_str("2");
  l->add_flag("-a,--all", list->all, "Also topics that are not in tofpilot's table");
  add_common(l, &list->common);
  l->callback([list, exit_code] { guarded(exit_code, "list", [&] { return run_list(*list); }); });

  auto echo = std::make_shared<EchoOptions>();
  CLI::App* e = topic->add_subcommand("echo", "Print the samples of a topic");
  e->add_option("topic", echo->topic, "Topic name, e.g. tofpilot/state")->required();
  e->add_option("--drone", echo->drone, "Only this drone_id");
  e->add_flag("--once", echo->once, "Exit after the first sample");
  e->add_flag("--json", echo->json, "One JSON object per line");
  e->add_option("--timeout", echo->timeout_s,
                "Exit with status 1 if no sample arrives within this many seconds");
  add_common(e, &echo->common);
  e->callback([echo, exit_code] { guarded(exit_code, "echo", [&] { return run_echo(*echo); }); });

  auto hz = std::make_shared<HzOptions>();
  CLI::App* h = topic->add_subcommand("hz", "Print the receive rate of a topic once a second");
  h->add_option("topic", hz->topic, "Topic name")->required();
  h->add_option("--drone", hz->drone, "Only this drone_id");
  h->add_option("--window", hz->window, "Intervals the statistics use")->default_str("1000");
  h->add_option("--duration", hz->duration_s, "Stop after this many seconds (default: Ctrl-C)");
  add_common(h, &hz->common);
  h->callback([hz, exit_code] { guarded(exit_code, "hz", [&] { return run_hz(*hz); }); });

  auto pub = std::make_shared<PubOptions>();
  CLI::App* p = topic->add_subcommand("pub", "Publish a sample repeatedly (default 1 Hz)");
  p->add_option("topic", pub->topic, "Topic name")->required();
  p->add_option("values", pub->values,
                "Fields as YAML or JSON, e.g. '{mode: velocity, vx_mps: 0.3, z_m: 0.5}'; "
                "fields not given are 0, enums by name")
      ->required();
  p->add_option("--drone", pub->drone, "Set drone_id");
  p->add_option("-r,--rate", pub->rate_hz, "Publishing rate in Hz (0.001 to 1,000,000)")
      ->check(CLI::Range(0.001, 1e6))
      ->default_str("1");
  p->add_flag("-1,--once", pub->once, "Publish one sample and exit");
  p->add_flag("--as-ground", pub->as_ground,
              "Allow a command as the ground station (source_id 0, reset_estop): refused "
              "without it, since nothing but DDS Security authenticates the source");
  p->add_option("-t,--times", pub->times,
                "Publish this many samples and exit (default: until Ctrl-C)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1'000'000'000}));
  p->add_option("--wait-matching", pub->wait_matching_s,
                "Wait up to this many seconds for a matching reader first")
      ->default_str("2");
  add_common(p, &pub->common);
  p->callback([pub, exit_code] { guarded(exit_code, "pub", [&] { return run_pub(*pub); }); });
}

}  // namespace tofpilot::dds::cli
