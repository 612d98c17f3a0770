// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/ground/recording.hpp"

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "tofpilot/host/outcome.hpp"
#include "tofpilot/idl/cdr.hpp"

namespace tofpilot::ground {
namespace {

using Clock = std::chrono::steady_clock;

std::string_view qos_name(idl::QosProfile q) { return idl::to_string(q); }

std::optional<idl::QosProfile> parse_qos_name(std::string_view s) {
  for (auto q : {idl::QosProfile::kSensor, idl::QosProfile::kCommand, idl::QosProfile::kState,
                 idl::QosProfile::kDecision}) {
    if (idl::to_string(q) == s) return q;
  }
  return std::nullopt;
}

bool yaml_true(const std::string& yaml, std::string_view key) {
  const auto at = yaml.find(std::string(key) + ":");
  if (at == std::string::npos) return false;
  const auto v = yaml.find_first_not_of(" ", at + key.size() + 1);
  return v != std::string::npos && yaml.compare(v, 4, "true") == 0;
}

}  // namespace

mcap::Metadata channel_metadata(idl::QosProfile qos) {
  const bool reliable = qos == idl::QosProfile::kCommand || qos == idl::QosProfile::kState;
  const bool transient = qos == idl::QosProfile::kState;
  // eProsima DDS Record & Replay's keys, so its replayer and tools read our files.
  return {
      {"qos", std::string("reliability: ") + (reliable ? "true" : "false") + "\ndurability: " +
                  (transient ? "true" : "false") + "\nownership: false\nkeyed: true\n"},
      {"ros2-types", "false"},
      {"partitions", ""},
      {"tofpilot.qos_profile", std::string(qos_name(qos))},
  };
}

idl::QosProfile replay_qos(const mcap::Channel& channel) {
  if (const auto it = channel.metadata.find("tofpilot.qos_profile"); it != channel.metadata.end()) {
    if (const auto q = parse_qos_name(it->second)) return *q;
  }
  if (const auto t = idl::find_topic(channel.topic)) return t->qos;
  if (const auto it = channel.metadata.find("qos"); it != channel.metadata.end()) {
    const bool reliable = yaml_true(it->second, "reliability");
    const bool transient = yaml_true(it->second, "durability");
    if (reliable) return transient ? idl::QosProfile::kState : idl::QosProfile::kCommand;
  }
  return idl::QosProfile::kSensor;
}

std::optional<idl::MessageKind> kind_of_type(std::string_view type_name) {
  for (const idl::TopicInfo& t : idl::kTopics) {
    if (t.type_name == type_name) return t.kind;
  }
  return std::nullopt;
}

std::optional<idl::MessageKind> kind_of_channel(const mcap::File& file,
                                                const mcap::Channel& channel) {
  const mcap::Schema* schema = file.schema_of(channel);
  if (schema == nullptr || channel.message_encoding != "cdr") return std::nullopt;
  return kind_of_type(schema->name);
}

std::uint16_t RecordingChannels::channel(const idl::TopicInfo& topic) {
  return channel(topic.name, topic.kind, topic.qos);
}

std::uint16_t RecordingChannels::channel(std::string_view topic_name, idl::MessageKind kind,
                                         idl::QosProfile qos) {
  if (const auto it = channels_.find(topic_name); it != channels_.end()) return it->second;
  const std::string_view type_name = idl::topic_of(kind).type_name;
  auto s = schemas_.find(type_name);
  if (s == schemas_.end()) {
    const std::string_view idl_text = idl::cdr::idl_text(kind);
    const std::uint16_t id = writer_->add_schema(
        type_name, "omgidl",
        std::span(reinterpret_cast<const std::uint8_t*>(idl_text.data()), idl_text.size()));
    s = schemas_.emplace(std::string(type_name), id).first;
  }
  const std::uint16_t id =
      writer_->add_channel(s->second, topic_name, "cdr", channel_metadata(qos));
  channels_.emplace(std::string(topic_name), id);
  return id;
}

// ---- Recorder ------------------------------------------------------------------------------

struct Recorder::Impl {
  struct Queued {
    std::uint16_t channel;
    dds::SerializedSample sample;
  };
  struct Topic {
    idl::TopicInfo info;
    std::uint16_t channel = 0;
    std::unique_ptr<dds::RawReader> reader;
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> filtered{0};
    std::atomic<std::uint64_t> written{0};
    std::atomic<std::uint64_t> missed{0};
    // The last sequence number per writer and drone (the reader's thread only).
    std::map<std::pair<dds::WriterId, std::uint16_t>, std::uint32_t> last_seq;
    bool counts_gaps = false;
  };

  RecorderOptions options;
  std::unique_ptr<mcap::Writer> writer;
  std::unique_ptr<dds::Participant> participant;
  std::vector<std::unique_ptr<Topic>> topics;
  std::map<std::uint16_t, Topic*> by_channel;

  std::mutex mutex;
  std::condition_variable cv;
  std::vector<Queued> queue;
  bool stopping = false;
  std::thread thread;
  std::uint32_t sequence = 0;
  mutable std::mutex stats_mutex;
  mcap::WriterStats stats;

  /// A sequence gap of this sample's writer and drone: samples that never arrived.
  static void count_gap(Topic* t, const dds::SerializedSample& s) {
    const auto seq = idl::cdr::peek_sequence(t->info.kind, s.payload);
    const auto drone = idl::cdr::peek_drone_id(s.payload);
    if (!seq || !drone || s.writer == 0) return;
    const auto [it, first] = t->last_seq.try_emplace({s.writer, *drone}, *seq);
    if (first) return;
    // Modular: 0xFFFFFFF0 then 2 is 17 missed across the wrap; a step back (or a jump of more
    // than 2^31) is a restarted writer, counted from there.
    const std::uint32_t step = *seq - it->second;
    if (step > 1 && step < 0x80000000u) t->missed.fetch_add(step - 1, std::memory_order_relaxed);
    it->second = *seq;
  }

  void on_sample(Topic* t, dds::SerializedSample&& s) {
    t->received.fetch_add(1, std::memory_order_relaxed);
    if (t->counts_gaps) count_gap(t, s);
    if (!options.drones.empty()) {
      const auto id = idl::cdr::peek_drone_id(s.payload);
      if (!id || options.drones.count(*id) == 0) {
        t->filtered.fetch_add(1, std::memory_order_relaxed);
        return;
      }
    }
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      queue.push_back({t->channel, std::move(s)});
      wake = queue.size() == 1;
    }
    if (wake) cv.notify_one();
  }

  void run() {
    std::vector<Queued> batch;
    Clock::time_point chunk_opened{};
    for (;;) {
      bool done = false;
      {
        std::unique_lock<std::mutex> lock(mutex);
        cv.wait_for(lock, std::chrono::milliseconds(50),
                    [this] { return !queue.empty() || stopping; });
        batch.swap(queue);
        done = stopping && batch.empty();
      }
      for (Queued& q : batch) {
        if (writer->open_chunk_bytes() == 0) chunk_opened = Clock::now();
        writer->write(q.channel, sequence++, q.sample.reception_timestamp_ns,
                      q.sample.source_timestamp_ns, q.sample.payload);
        by_channel[q.channel]->written.fetch_add(1, std::memory_order_relaxed);
      }
      batch.clear();
      if (writer->open_chunk_bytes() > 0 && Clock::now() - chunk_opened >= options.max_chunk_age) {
        writer->flush_chunk();
      }
      {
        std::lock_guard<std::mutex> lock(stats_mutex);
        stats = writer->stats();
      }
      if (done) return;
    }
  }
};

Recorder::Recorder(RecorderOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  std::vector<idl::TopicInfo> selected;
  if (m.options.topics.empty()) {
    selected.assign(idl::kTopics.begin(), idl::kTopics.end());
  } else {
    for (const std::string& name : m.options.topics) {
      const auto t = idl::find_topic(name);
      if (!t) {
        std::string known;
        for (const idl::TopicInfo& k : idl::kTopics) known += " " + std::string(k.name);
        throw RecordingError("unknown topic '" + name + "' (known:" + known + ")");
      }
      selected.push_back(*t);
    }
  }
  m.writer = std::make_unique<mcap::Writer>(m.options.path, m.options.writer);
  mcap::Metadata meta = m.options.extra_metadata;
  meta["vendor"] = std::string(dds::to_string(m.options.participant.vendor));
  meta["domain"] = std::to_string(m.options.participant.domain_id);
  meta["recorder"] = "tofpilot record";
  m.writer->add_metadata("tofpilot", meta);
  RecordingChannels channels(m.writer.get());
  m.participant = dds::Participant::create(m.options.participant);
  for (const idl::TopicInfo& info : selected) {
    auto t = std::make_unique<Impl::Topic>();
    t->info = info;
    t->counts_gaps = info.kind != idl::MessageKind::kCommand &&
                     info.kind != idl::MessageKind::kAvoidanceDecision;
    t->channel = channels.channel(info);
    m.by_channel[t->channel] = t.get();
    m.topics.push_back(std::move(t));
  }
  for (auto& t : m.topics) {
    // A deep per-drone history: a burst waits in the reader instead of being overwritten.
    t->reader = m.participant->create_raw_reader({.topic = std::string(t->info.name),
                                                  .kind = t->info.kind,
                                                  .qos = t->info.qos,
                                                  .history_depth = 256});
    Impl::Topic* raw = t.get();
    Impl* impl = &m;
    t->reader->on_sample(
        [impl, raw](dds::SerializedSample&& s) { impl->on_sample(raw, std::move(s)); });
  }
  // Last: a throw above must not leave a joinable thread (samples queue until it runs).
  m.thread = std::thread([this] { impl_->run(); });
}

Recorder::~Recorder() {
  try {
    stop();
  } catch (...) {  // NOLINT(bugprone-empty-catch): stop() already reported through the file
  }
}

void Recorder::stop() {
  Impl& m = *impl_;
  if (!m.thread.joinable()) return;
  for (auto& t : m.topics) {
    if (t->reader) t->reader->on_sample(nullptr);
  }
  for (auto& t : m.topics) t->reader.reset();
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.stopping = true;
  }
  m.cv.notify_one();
  m.thread.join();
  m.participant.reset();
  m.writer->close();
  std::lock_guard<std::mutex> lock(m.stats_mutex);
  m.stats = m.writer->stats();
}

std::map<std::string, TopicCounts> Recorder::counts() const {
  std::map<std::string, TopicCounts> out;
  for (const auto& t : impl_->topics) {
    out[std::string(t->info.name)] = {t->received.load(), t->filtered.load(), t->written.load(),
                                      t->missed.load()};
  }
  return out;
}

mcap::WriterStats Recorder::writer_stats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  return impl_->stats;
}

std::map<std::string, std::uint32_t> Recorder::matched_writers() const {
  std::map<std::string, std::uint32_t> out;
  for (const auto& t : impl_->topics) {
    out[std::string(t->info.name)] = t->reader ? t->reader->status().matched : 0;
  }
  return out;
}

// ---- replay --------------------------------------------------------------------------------

bool ReplayReport::complete() const noexcept {
  if (!skipped_channels.empty() || !file_problems.empty() || messages_lost_in_file > 0) {
    return false;
  }
  for (const auto& [topic, n] : rejected) {
    if (n > 0) return false;
  }
  return true;
}

namespace {

struct ReplayWriter {
  std::string topic;
  std::unique_ptr<dds::RawWriter> writer;
};
using ReplayWriters = std::map<std::uint16_t, ReplayWriter>;  // by channel id

/// Whether a channel can be replayed (then `*kind` is its message kind), or why not.
Outcome<std::string> replayable(const mcap::File& file, const mcap::Channel& ch,
                                std::optional<idl::MessageKind>* kind) {
  const mcap::Schema* schema = file.schema_of(ch);
  if (schema == nullptr) return std::string("has no schema");
  if (!(*kind = kind_of_type(schema->name))) {
    return "carries '" + schema->name + "', not a tofpilot type";
  }
  if (ch.message_encoding != "cdr") {
    return "has message encoding '" + ch.message_encoding + "', not cdr";
  }
  if (const auto t = idl::find_topic(ch.topic); t && t->kind != **kind) {
    return "carries '" + schema->name + "' but the topic table gives it " +
           std::string(idl::topic_of(t->kind).type_name);
  }
  return {};
}

/// A raw writer per replayable channel of the wanted topics; what is skipped is reported.
ReplayWriters open_writers(const mcap::File& file, const std::set<std::string>& wanted,
                           dds::Participant& participant, ReplayReport* report) {
  ReplayWriters writers;
  std::set<std::string> in_file;  // topics of the channels looked at
  for (const auto& [id, ch] : file.channels) {
    if (!wanted.empty() && wanted.count(ch.topic) == 0) continue;
    in_file.insert(ch.topic);
    std::optional<idl::MessageKind> kind;
    if (const auto r = replayable(file, ch, &kind); !r.ok()) {
      report->skipped_channels.push_back("channel " + std::to_string(id) + " '" + ch.topic + "' " +
                                         r.error() + ": skipped");
      continue;
    }
    writers[id] = {
        ch.topic,
        participant.create_raw_writer(
            {.topic = ch.topic, .kind = *kind, .qos = replay_qos(ch), .history_depth = 0})};
    report->published[ch.topic] = 0;
    report->rejected[ch.topic] = 0;
  }
  for (const std::string& t : wanted) {
    if (in_file.count(t) == 0)
      report->skipped_channels.push_back("topic '" + t + "' is not in the file");
  }
  return writers;
}

/// The messages of the opened channels inside the --start/--end window, in log-time order.
std::vector<const mcap::Message*> messages_to_replay(const mcap::File& file,
                                                     const ReplayWriters& writers,
                                                     const ReplayOptions& o) {
  std::vector<const mcap::Message*> messages;
  for (const mcap::Message* m : file.by_log_time()) {
    if (writers.count(m->channel_id) != 0) messages.push_back(m);
  }
  if (messages.empty()) return messages;
  const std::uint64_t t0 = messages.front()->log_time_ns;
  std::erase_if(messages, [&](const mcap::Message* m) {
    const double t = static_cast<double>(m->log_time_ns - t0) * 1e-9;
    return !((!o.start_s || t >= *o.start_s) && (!o.end_s || t <= *o.end_s));
  });
  return messages;
}

bool stopped(const ReplayOptions& o) { return o.stop != nullptr && o.stop->load(); }

/// Volatile topics drop what is written before a reader matched: waits for the first one,
/// then lets its side of discovery settle.
void wait_for_subscribers(const ReplayWriters& writers, const ReplayOptions& o) {
  const auto wait_end = Clock::now() + o.wait_for_subscribers;
  bool matched = false;
  for (;;) {
    for (const auto& [id, w] : writers) matched |= w.writer->status().matched > 0;
    if (matched || Clock::now() >= wait_end || stopped(o)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (matched) {
    const auto settle_end = Clock::now() + o.settle;
    while (Clock::now() < settle_end && !stopped(o)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

/// Publishes with the recorded timing x rate (as fast as possible at rate 0), once or in loops.
void publish(const std::vector<const mcap::Message*>& messages, ReplayWriters& writers,
             const ReplayOptions& o, ReplayReport* report) {
  do {
    const auto loop_start = Clock::now();
    const std::uint64_t first = messages.front()->log_time_ns;
    for (const mcap::Message* m : messages) {
      if (stopped(o)) break;
      if (o.rate > 0) {
        const auto due = loop_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                          static_cast<double>(m->log_time_ns - first) / o.rate));
        std::this_thread::sleep_until(due);
      }
      ReplayWriter& w = writers.at(m->channel_id);
      if (w.writer->write(m->data)) {
        ++report->published[w.topic];
      } else {
        ++report->rejected[w.topic];
      }
    }
    ++report->loops;
  } while (o.loop && !stopped(o));
}

}  // namespace

ReplayReport replay(const ReplayOptions& o) {
  ReplayReport report;
  const mcap::File file = mcap::File::read(o.path);
  report.file_problems = file.problems;
  report.messages_lost_in_file = file.messages_lost();
  const std::set<std::string> wanted(o.topics.begin(), o.topics.end());
  auto participant = dds::Participant::create(o.participant);
  ReplayWriters writers = open_writers(file, wanted, *participant, &report);
  if (writers.empty()) return report;
  const std::vector<const mcap::Message*> messages = messages_to_replay(file, writers, o);
  if (messages.empty()) return report;
  wait_for_subscribers(writers, o);
  if (o.log) {
    o.log("replaying " + std::to_string(messages.size()) + " messages on " +
          std::to_string(writers.size()) + " topics at rate " + std::to_string(o.rate));
  }
  const auto wall_start = Clock::now();
  publish(messages, writers, o, &report);
  // Reliable topics: let the readers have the last samples before the participant goes.
  for (auto& [id, w] : writers) (void)w.writer->wait_for_acknowledgments(std::chrono::seconds(2));
  report.duration_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return report;
}

}  // namespace tofpilot::ground
