// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/ground/station.hpp"

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <thread>

namespace tofpilot::ground {

using Clock = std::chrono::steady_clock;

std::string_view to_string(LinkHealth h) noexcept {
  switch (h) {
    case LinkHealth::kOk: return "ok";
    case LinkHealth::kStale: return "stale";
    case LinkHealth::kLost: return "lost";
  }
  return "?";
}

namespace {

constexpr std::uint16_t kGroundSource = idl::command_source::kGround;
constexpr std::uint16_t kAvoidSource = 1;

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

double since(Clock::time_point then, Clock::time_point now) {
  return std::chrono::duration<double>(now - then).count();
}

/// Receive times of one topic for one drone, trimmed to the rate window.
struct Arrivals {
  std::deque<Clock::time_point> times;
  std::uint64_t count = 0;
  void add(Clock::time_point t, double window_s) {
    times.push_back(t);
    ++count;
    trim(t, window_s);
  }
  void trim(Clock::time_point now, double window_s) {
    while (!times.empty() && since(times.front(), now) > window_s) times.pop_front();
  }
  [[nodiscard]] TopicTraffic traffic(Clock::time_point now, double window_s,
                                     double uptime_s) const {
    TopicTraffic t;
    t.count = count;
    if (!times.empty()) t.age_s = since(times.back(), now);
    std::size_t n = 0;
    for (const auto& x : times) n += since(x, now) <= window_s ? 1u : 0u;
    const double span = std::min(window_s, std::max(uptime_s, 1e-3));
    t.rate_hz = static_cast<double>(n) / span;
    if (count > 0 && t.age_s < 0.0) t.age_s = 0.0;
    return t;
  }
};

bool is_up(idl::FlightMode m) noexcept {
  return m == idl::FlightMode::kFlying || m == idl::FlightMode::kTakingOff;
}

}  // namespace

struct GroundStation::Impl {
  StationConfig config;
  Clock::time_point start = Clock::now();
  // What the listeners update, declared before the endpoints so that it outlives them
  // (members are destroyed in reverse order, also when the constructor throws).
  /// One publisher of a drone's state (normally exactly one: the simulator or the bridge).
  struct StateWriter {
    idl::DroneState last{};
    Clock::time_point heard{};
  };
  struct Record {
    std::optional<idl::DroneState> state, truth;
    std::map<dds::WriterId, StateWriter> state_writers;
    std::optional<idl::AvoidanceDecision> decision;
    std::optional<idl::Command> command;
    std::optional<idl::LinkStatus> link;
    Arrivals depth, states, commands, decisions;
    std::optional<Clock::time_point> last_heard;
    std::map<std::uint32_t, Clock::time_point> avoid_senders;
  };
  mutable std::mutex mutex;
  std::condition_variable state_changed;
  std::map<std::uint16_t, Record> drones;
  std::optional<idl::SimClock> clock;
  Clock::time_point clock_time{};
  std::uint32_t seq = 0;
  // Three participants, so that each has its own sockets and receive threads: `participant` for
  // what confirms commands and judges links (state, truth, link, clock) and writes commands;
  // `traffic` for the busy topics that are only counted (depth, decision); `commands` for the
  // command topic, which anyone may flood. A command flood then delays neither the states that
  // confirm an emergency stop nor the decisions the monitor shows.
  std::unique_ptr<dds::Participant> participant, traffic, commands;
  std::unique_ptr<dds::Reader<idl::DroneState>> state_reader, truth_reader;
  std::unique_ptr<dds::Reader<idl::DepthFrame>> depth_reader;
  std::unique_ptr<dds::Reader<idl::AvoidanceDecision>> decision_reader;
  std::unique_ptr<dds::Reader<idl::Command>> command_reader;
  std::unique_ptr<dds::Reader<idl::LinkStatus>> link_reader;
  std::unique_ptr<dds::Reader<idl::SimClock>> clock_reader;
  std::unique_ptr<dds::Writer<idl::Command>> command_writer;
  std::unique_ptr<dds::Writer<idl::Command>> estop_writer;  ///< tofpilot/estop

  bool wanted(std::uint16_t id) const {
    return config.drones.empty() || config.drones.count(id) != 0;
  }
};

GroundStation::GroundStation(const StationConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  std::random_device entropy;
  while (sender_ == 0) sender_ = entropy();
  m.participant = dds::Participant::create(config.dds);
  dds::ParticipantConfig traffic_config = config.dds;
  traffic_config.name += " (traffic)";
  m.traffic = dds::Participant::create(traffic_config);
  dds::ParticipantConfig commands_config = config.dds;
  commands_config.name += " (commands)";
  m.commands = dds::Participant::create(commands_config);
  const double window = config.rate_window_s;
  m.state_reader = m.participant->create_reader<idl::DroneState>();
  m.state_reader->on_sample_from([&m, window](const idl::DroneState& s, dds::WriterId writer) {
    if (!m.wanted(s.drone_id)) return;
    {
      const std::lock_guard<std::mutex> lock(m.mutex);
      auto& r = m.drones[s.drone_id];
      const auto now = Clock::now();
      r.state = s;
      r.states.add(now, window);
      r.last_heard = now;
      r.state_writers[writer] = {s, now};
      // Forget publishers silent for a minute (a restarted simulator has a new writer).
      std::erase_if(r.state_writers,
                    [&](const auto& kv) { return since(kv.second.heard, now) > 60.0; });
    }
    m.state_changed.notify_all();
  });
  dds::ReaderOptions truth_options;
  truth_options.topic = "tofpilot/truth";
  m.truth_reader = m.participant->create_reader<idl::DroneState>(truth_options);
  m.truth_reader->on_sample([&m](const idl::DroneState& s) {
    if (!m.wanted(s.drone_id)) return;
    const std::lock_guard<std::mutex> lock(m.mutex);
    m.drones[s.drone_id].truth = s;
  });
  m.depth_reader = m.traffic->create_reader<idl::DepthFrame>();
  m.depth_reader->on_sample([&m, window](const idl::DepthFrame& f) {
    if (!m.wanted(f.drone_id)) return;
    const std::lock_guard<std::mutex> lock(m.mutex);
    m.drones[f.drone_id].depth.add(Clock::now(), window);
  });
  m.decision_reader = m.traffic->create_reader<idl::AvoidanceDecision>();
  m.decision_reader->on_sample([&m, window](const idl::AvoidanceDecision& d) {
    if (!m.wanted(d.drone_id)) return;
    const std::lock_guard<std::mutex> lock(m.mutex);
    auto& r = m.drones[d.drone_id];
    r.decision = d;
    r.decisions.add(Clock::now(), window);
  });
  m.command_reader = m.commands->create_reader<idl::Command>();
  m.command_reader->on_sample([&m, window](const idl::Command& c) {
    if (!m.wanted(c.drone_id)) return;
    const std::lock_guard<std::mutex> lock(m.mutex);
    auto& r = m.drones[c.drone_id];
    const auto now = Clock::now();
    r.command = c;
    r.commands.add(now, window);
    if (c.source_id == kAvoidSource) r.avoid_senders[c.sender] = now;
  });
  m.link_reader = m.participant->create_reader<idl::LinkStatus>();
  m.link_reader->on_sample([&m](const idl::LinkStatus& l) {
    if (!m.wanted(l.drone_id)) return;
    const std::lock_guard<std::mutex> lock(m.mutex);
    m.drones[l.drone_id].link = l;
  });
  m.clock_reader = m.participant->create_reader<idl::SimClock>();
  m.clock_reader->on_sample([&m](const idl::SimClock& c) {
    const std::lock_guard<std::mutex> lock(m.mutex);
    m.clock = c;
    m.clock_time = Clock::now();
  });
  m.command_writer = m.participant->create_writer<idl::Command>();
  dds::WriterOptions estop_options;
  estop_options.topic = "tofpilot/estop";
  m.estop_writer = m.participant->create_writer<idl::Command>(estop_options);
}

GroundStation::~GroundStation() {
  Impl& m = *impl_;
  // Listeners first (they use the records), then endpoints, then the participant.
  m.state_reader.reset();
  m.truth_reader.reset();
  m.depth_reader.reset();
  m.decision_reader.reset();
  m.command_reader.reset();
  m.link_reader.reset();
  m.clock_reader.reset();
  m.command_writer.reset();
  m.estop_writer.reset();
  m.commands.reset();
  m.traffic.reset();
  m.participant.reset();
}

StationView GroundStation::view() const {
  const Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.mutex);
  const auto now = Clock::now();
  const double window = m.config.rate_window_s;
  StationView v;
  v.uptime_s = since(m.start, now);
  if (m.clock) {
    v.clock = m.clock;
    v.clock_age_s = since(m.clock_time, now);
    if (m.clock->pacing == idl::ClockPacing::kFinished) {
      v.alerts.push_back("simulation finished at " +
                         seconds_text(static_cast<double>(m.clock->sim_time_ns) * 1e-9));
    } else if (v.clock_age_s > m.config.lost_after_s) {
      v.alerts.push_back("simulator clock silent for " + seconds_text(v.clock_age_s) +
                         " (simulator gone?)");
    }
  }
  // A swarm: more than one drone up. Positions in it are comparable only in the shared frame.
  int drones_up = 0;
  for (const auto& [id, r] : m.drones) drones_up += r.state && is_up(r.state->flight_mode) ? 1 : 0;
  for (const auto& [id, r] : m.drones) {
    DroneView d;
    d.drone_id = id;
    d.state = r.state;
    d.truth = r.truth;
    d.decision = r.decision;
    d.command = r.command;
    d.link = r.link;
    d.depth = r.depth.traffic(now, window, v.uptime_s);
    d.state_traffic = r.states.traffic(now, window, v.uptime_s);
    d.command_traffic = r.commands.traffic(now, window, v.uptime_s);
    d.decision_traffic = r.decisions.traffic(now, window, v.uptime_s);
    for (const auto& [sender, heard] : r.avoid_senders) {
      d.avoid_senders += since(heard, now) <= window ? 1 : 0;
    }
    const double state_age = d.state_traffic.age_s;
    d.health = state_age < 0.0 || state_age > m.config.lost_after_s ? LinkHealth::kLost
               : state_age > m.config.stale_after_s                 ? LinkHealth::kStale
                                                                    : LinkHealth::kOk;
    if (d.health == LinkHealth::kLost) {
      d.alerts.push_back(state_age < 0.0
                             ? "no state received yet"
                             : "no state for " + seconds_text(state_age) + ": link lost");
    } else if (d.health == LinkHealth::kStale) {
      d.alerts.push_back("no state for " + seconds_text(state_age));
    }
    for (const auto& [writer, w] : r.state_writers) {
      d.state_publishers += since(w.heard, now) <= m.config.stale_after_s ? 1 : 0;
    }
    if (d.state_publishers > 1) {
      d.alerts.push_back(std::to_string(d.state_publishers) +
                         " publishers of its state (a spoofer, or a second simulator or bridge): "
                         "commands are confirmed only when all of them agree");
    }
    if (d.avoid_senders > 1) {
      d.alerts.push_back(std::to_string(d.avoid_senders) +
                         " avoidance participants command it (one should stand by)");
    }
    if (r.state) {
      if (r.state->flight_mode == idl::FlightMode::kCrashed) d.alerts.push_back("crashed");
      if (drones_up > 1 && is_up(r.state->flight_mode) &&
          r.state->position_frame != idl::PositionFrame::kWorld) {
        d.alerts.push_back("flies in a swarm without a shared position frame (" +
                           std::string(idl::to_string(r.state->position_frame)) +
                           "): nothing keeps it apart from the others but its sensor");
      }
      if (r.state->flight_mode == idl::FlightMode::kStopped) {
        d.alerts.push_back("emergency stop latched (tofpilot ground reset to clear it)");
      }
      if (r.state->battery_state == idl::BatteryState::kLowPower) {
        char volts[32];
        std::snprintf(volts, sizeof volts, "battery low (%.2f V)",
                      static_cast<double>(r.state->battery_v));
        d.alerts.push_back(volts);
      }
      if (r.state->flight_mode == idl::FlightMode::kFlying && d.health == LinkHealth::kOk &&
          d.decision_traffic.age_s > 1.0) {
        d.alerts.push_back("flying without avoidance decisions for " +
                           seconds_text(d.decision_traffic.age_s) +
                           " (avoidance participant gone?)");
      }
    }
    if (r.link && r.link->quality_pct < 50) {
      d.alerts.push_back("link quality " + std::to_string(r.link->quality_pct) + " %");
    }
    v.drones.push_back(std::move(d));
  }
  return v;
}

std::vector<std::uint16_t> GroundStation::drones() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<std::uint16_t> out;
  for (const auto& [id, r] : impl_->drones) {
    if (r.state || r.truth) out.push_back(id);
  }
  return out;
}

bool GroundStation::wait_for_drones(const std::set<std::uint16_t>& wanted,
                                    std::chrono::milliseconds timeout) {
  Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mutex);
  return m.state_changed.wait_for(lock, timeout, [&] {
    if (wanted.empty()) {
      return std::any_of(m.drones.begin(), m.drones.end(),
                         [](const auto& kv) { return kv.second.state.has_value(); });
    }
    return std::all_of(wanted.begin(), wanted.end(), [&](std::uint16_t id) {
      const auto it = m.drones.find(id);
      return it != m.drones.end() && it->second.state.has_value();
    });
  });
}

bool GroundStation::wait_for_command_reader(std::chrono::milliseconds timeout) {
  // Another participant's reader: the station's own command reader (on its `commands`
  // participant) is discovered and matched too, so one more than that.
  const auto remote_readers = [&] {
    int n = 0;
    for (const auto& e : impl_->participant->discovered_endpoints()) {
      if (!e.is_writer && e.topic == idl::topic_of(idl::MessageKind::kCommand).name) ++n;
    }
    return n;
  };
  const auto end = Clock::now() + timeout;
  while (remote_readers() < 2 || impl_->command_writer->status().matched < 2) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

namespace {

/// Whether a state in flight mode `now` shows the effect of `mode`.
bool shows_effect(idl::CommandMode mode, idl::FlightMode now) {
  switch (mode) {
    case idl::CommandMode::kTakeOff: return is_up(now);
    case idl::CommandMode::kLand:
      return now == idl::FlightMode::kLanding || now == idl::FlightMode::kLanded ||
             now == idl::FlightMode::kCrashed || now == idl::FlightMode::kStopped;
    // Only the drone's own latch says it: "landed" is not stopped (it may take off again).
    case idl::CommandMode::kEmergencyStop:
      return now == idl::FlightMode::kStopped || now == idl::FlightMode::kCrashed;
    case idl::CommandMode::kResetEmergencyStop: return now == idl::FlightMode::kLanded;
    case idl::CommandMode::kIdle:
    case idl::CommandMode::kVelocity: return true;
  }
  return false;
}

/// A command the drone's state shows it will not carry out: take-off while stopped.
bool refuses(idl::CommandMode mode, idl::FlightMode now) {
  return mode == idl::CommandMode::kTakeOff && now == idl::FlightMode::kStopped;
}

/// The emergency stop is sent whatever the state says (a state can lie).
bool always_sent(idl::CommandMode mode) { return mode == idl::CommandMode::kEmergencyStop; }

/// The stop and its reset travel on tofpilot/estop; the reset only there (a copy delayed on a
/// flooded tofpilot/command must never arrive after a newer stop and clear it).
bool on_estop_topic(idl::CommandMode mode) {
  return mode == idl::CommandMode::kEmergencyStop || mode == idl::CommandMode::kResetEmergencyStop;
}
bool on_command_topic(idl::CommandMode mode) {
  return mode != idl::CommandMode::kResetEmergencyStop;
}

}  // namespace

std::string_view to_string(CommandResult r) noexcept {
  switch (r) {
    case CommandResult::kConfirmed: return "confirmed";
    case CommandResult::kAlready: return "already";
    case CommandResult::kRefused: return "refused";
    case CommandResult::kTimedOut: return "timed_out";
  }
  return "?";
}

/// The publishers of one drone's state when a command was sent, and their seq then: each of
/// them must speak again, and agree, before the command counts as confirmed.
struct GroundStation::Snapshot {
  std::map<dds::WriterId, std::uint32_t> seq;
};

/// What the publishers of one drone's state say, judged for one command.
struct GroundStation::Verdict {
  bool all_show = false;    ///< every publisher shows the effect
  bool all_refuse = false;  ///< every publisher says it will not
  bool all_new = false;     ///< every publisher of the snapshot has sent a new sample since
  bool any_up = false;      ///< a publisher says taking off, flying or landing
  idl::FlightMode mode = idl::FlightMode::kLanded;  ///< the latest publisher's
  Clock::time_point heard{};                        ///< the last of those samples
  int publishers = 0;
  std::string disagreement;  ///< "" or what the publishers say, for people
};

GroundStation::Snapshot GroundStation::snapshot(std::uint16_t id) const {
  // Caller holds the mutex. Every publisher heard within the lost window: one that has since
  // gone quiet (a hung simulator) must not leave a spoofer the only one to be asked.
  Snapshot s;
  const auto it = impl_->drones.find(id);
  if (it == impl_->drones.end()) return s;
  const auto now = Clock::now();
  for (const auto& [writer, w] : it->second.state_writers) {
    if (since(w.heard, now) <= impl_->config.lost_after_s) s.seq[writer] = w.last.seq;
  }
  return s;
}

GroundStation::Verdict GroundStation::judge(std::uint16_t id, idl::CommandMode mode,
                                            const Snapshot* sent) const {
  // Caller holds the mutex. Asked: the publishers of `sent` if any were heard then, else those
  // heard within the stale window now (a drone that first spoke after the command).
  Verdict v;
  const auto it = impl_->drones.find(id);
  if (it == impl_->drones.end()) return v;
  const auto now = Clock::now();
  const auto& writers = it->second.state_writers;
  std::vector<std::pair<dds::WriterId, const Impl::StateWriter*>> asked;
  if (sent != nullptr && !sent->seq.empty()) {
    for (const auto& [writer, seq] : sent->seq) {
      const auto w = writers.find(writer);
      asked.emplace_back(writer, w == writers.end() ? nullptr : &w->second);
    }
  } else {
    for (const auto& [writer, w] : writers) {
      if (since(w.heard, now) <= impl_->config.stale_after_s) asked.emplace_back(writer, &w);
    }
  }
  bool show = true, refuse = true, fresh = true;
  std::set<idl::FlightMode> modes;
  for (const auto& [writer, w] : asked) {
    ++v.publishers;
    if (w == nullptr) {  // forgotten since: it cannot agree
      show = refuse = fresh = false;
      continue;
    }
    const idl::FlightMode fm = w->last.flight_mode;
    modes.insert(fm);
    show = show && shows_effect(mode, fm);
    refuse = refuse && refuses(mode, fm);
    v.any_up = v.any_up || is_up(fm) || fm == idl::FlightMode::kLanding;
    if (sent != nullptr) {
      const auto before = sent->seq.find(writer);
      fresh = fresh && (before == sent->seq.end() || w->last.seq != before->second);
    }
    if (w->heard >= v.heard) {
      v.heard = w->heard;
      v.mode = fm;
    }
  }
  if (v.publishers == 0) return v;
  v.all_show = show;
  v.all_refuse = refuse;
  v.all_new = fresh;
  if (modes.size() > 1) {
    v.disagreement = std::to_string(v.publishers) + " state publishers disagree:";
    for (const idl::FlightMode fm : modes) v.disagreement += " " + std::string(idl::to_string(fm));
  }
  return v;
}

std::vector<CommandOutcome> GroundStation::command(const std::vector<std::uint16_t>& targets,
                                                   idl::CommandMode mode, float height_m,
                                                   std::chrono::milliseconds timeout) {
  Impl& m = *impl_;
  const bool reset = mode == idl::CommandMode::kResetEmergencyStop;
  std::vector<CommandOutcome> out;
  std::map<std::uint16_t, Snapshot> sent_to;
  {
    // A state already showing the effect (e.g. land on a landed drone) would confirm nothing:
    // for those, say so instead of timing anything. Never for the stop. A reset only for a
    // drone whose every publisher says stopped: sent to a flying one, it would wait there and
    // clear the next stop.
    const std::lock_guard<std::mutex> lock(m.mutex);
    for (const std::uint16_t id : targets) {
      CommandOutcome o;
      o.drone_id = id;
      const Verdict v = judge(id, mode, nullptr);
      sent_to[id] = snapshot(id);
      if (!always_sent(mode) && !reset && v.publishers > 0 && v.all_show) {
        o.result = CommandResult::kAlready;
        o.flight_mode = v.mode;
        o.detail = "already " + std::string(idl::to_string(v.mode));
      } else if (reset) {
        bool all_stopped = v.publishers > 0;
        const auto it = m.drones.find(id);
        for (const auto& [writer, seq] : sent_to[id].seq) {
          const auto& w = it->second.state_writers.at(writer);
          all_stopped = all_stopped && w.last.flight_mode == idl::FlightMode::kStopped;
        }
        if (!all_stopped) {
          o.result = CommandResult::kRefused;
          o.flight_mode = v.publishers > 0 ? std::optional(v.mode) : std::nullopt;
          o.detail = v.publishers == 0
                         ? "not sent: no state of it heard"
                         : "not sent: it is not stopped (" + std::string(idl::to_string(v.mode)) +
                               ")" + (v.disagreement.empty() ? "" : "; " + v.disagreement);
        }
      }
      out.push_back(o);
    }
  }
  const auto send = [&](std::uint16_t id) {
    idl::Command c{};
    c.drone_id = id;
    c.mode = mode;
    c.source_id = kGroundSource;
    c.sender = sender_;
    c.seq = ++m.seq;
    c.stamp_ns = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count());
    c.z_m = height_m;
    // The stop and its reset on their own topic first: a flood of commands cannot delay it.
    if (on_estop_topic(mode)) m.estop_writer->write(c);
    if (on_command_topic(mode)) m.command_writer->write(c);
  };
  const auto pending = [](const CommandOutcome& o) {
    return o.result == CommandResult::kTimedOut && o.detail.empty();
  };
  const auto send_pending = [&] {
    for (const CommandOutcome& o : out) {
      if (pending(o)) send(o.drone_id);
    }
  };
  const auto sent = Clock::now();
  send_pending();
  // Sent again every 100 ms until a state shows it: a reader that this writer matched a moment
  // ago may not have matched it back yet and drop the first sample. The commands are
  // idempotent (take-off acts only on a landed drone, land and stop only on a flying one).
  constexpr auto kResendEvery = std::chrono::milliseconds(100);
  auto next_resend = sent + kResendEvery;
  const auto deadline = sent + timeout;
  std::unique_lock<std::mutex> lock(m.mutex);
  for (;;) {
    bool any_pending = false;
    for (CommandOutcome& o : out) {
      if (!pending(o)) continue;
      // Confirmed only by new samples (seq moved on) from every publisher of the drone's state
      // heard when the command went out: a second publisher (a spoofer) can delay a
      // confirmation, never fake one, and neither can a publisher that went quiet since.
      const Verdict v = judge(o.drone_id, mode, &sent_to[o.drone_id]);
      if (reset && v.any_up) {  // took off (or was never down): the reset must stop here
        o.result = CommandResult::kRefused;
        o.flight_mode = v.mode;
        o.detail = "stopped resending: it says " + std::string(idl::to_string(v.mode));
        continue;
      }
      if (v.publishers > 0 && v.all_new && (v.all_show || v.all_refuse)) {
        o.result = v.all_show ? CommandResult::kConfirmed : CommandResult::kRefused;
        o.flight_mode = v.mode;
        o.detail = v.all_show ? std::string(idl::to_string(v.mode))
                              : "refused: " + std::string(idl::to_string(v.mode)) +
                                    " (the emergency stop is latched: tofpilot ground reset)";
        o.latency_ms = std::chrono::duration<double, std::milli>(v.heard - sent).count();
        continue;
      }
      o.publishers_disagree = v.disagreement;
      any_pending = true;
    }
    if (!any_pending) break;
    const auto now = Clock::now();
    if (now >= deadline) {
      for (CommandOutcome& o : out) {
        if (!pending(o)) continue;
        o.detail = "no state showing it within " +
                   seconds_text(std::chrono::duration<double>(timeout).count()) +
                   (o.publishers_disagree.empty() ? "" : " (" + o.publishers_disagree + ")");
      }
      break;
    }
    if (now >= next_resend) {
      lock.unlock();
      send_pending();
      lock.lock();
      next_resend += kResendEvery;
      continue;
    }
    m.state_changed.wait_until(lock, std::min(deadline, next_resend));
  }
  return out;
}

}  // namespace tofpilot::ground
