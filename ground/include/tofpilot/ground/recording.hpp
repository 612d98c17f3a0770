// SPDX-License-Identifier: Apache-2.0
// Record and replay tofpilot topics as MCAP (docs/recording.md). The layout is eProsima DDS
// Record & Replay's, so Foxglove and other MCAP tools open our files and theirs replay here:
//   schema   name = DDS type name, encoding `omgidl`, data = the type's IDL file
//   channel  topic = DDS topic name, message encoding `cdr`, metadata `qos` (YAML of
//            reliability / durability / ownership / keyed), `ros2-types`, `partitions`, plus
//            `tofpilot.qos_profile` (sensor / command / state / decision)
//   message  data = the SerializedPayload as received (encapsulation header included),
//            log time = reception (CLOCK_REALTIME), publish time = the writer's source stamp,
//            sequence = one counter over the file
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tofpilot/dds/participant.hpp"
#include "tofpilot/ground/mcap.hpp"
#include "tofpilot/host/error.hpp"
#include "tofpilot/idl/topics.hpp"

namespace tofpilot::ground {

/// The channel metadata a recording carries for a topic with this QoS.
[[nodiscard]] mcap::Metadata channel_metadata(idl::QosProfile qos);
/// The QoS to replay a channel with: `tofpilot.qos_profile`, else the topic table's for the
/// topic, else the closest profile to eProsima's `qos` YAML, else sensor.
[[nodiscard]] idl::QosProfile replay_qos(const mcap::Channel& channel);
/// The kind whose DDS type name this is (tofpilot::msg::DepthFrame, ...).
[[nodiscard]] std::optional<idl::MessageKind> kind_of_type(std::string_view type_name);
/// The kind a channel of `file` carries: its schema exists, names a tofpilot type, and the
/// message encoding is `cdr`; nullopt otherwise.
[[nodiscard]] std::optional<idl::MessageKind> kind_of_channel(const mcap::File& file,
                                                              const mcap::Channel& channel);

/// Writes the schema + channel of `topic` (once) and returns the channel id.
class RecordingChannels {
 public:
  explicit RecordingChannels(mcap::Writer* writer) : writer_(writer) {}
  std::uint16_t channel(const idl::TopicInfo& topic);
  std::uint16_t channel(std::string_view topic_name, idl::MessageKind kind, idl::QosProfile qos);

 private:
  mcap::Writer* writer_;
  std::map<std::string, std::uint16_t, std::less<>> schemas_;
  std::map<std::string, std::uint16_t, std::less<>> channels_;
};

struct RecorderOptions {
  std::filesystem::path path;
  std::vector<std::string> topics;  ///< empty: every topic of the table
  std::set<std::uint16_t> drones;   ///< empty: every drone
  mcap::WriterOptions writer;
  /// A chunk is also closed once its first message is this old: what a crash can lose.
  std::chrono::milliseconds max_chunk_age{1000};
  dds::ParticipantConfig participant;
  mcap::Metadata extra_metadata;  ///< added to the `tofpilot` metadata record (e.g. world)
};

struct TopicCounts {
  std::uint64_t received = 0;  ///< samples the readers delivered
  std::uint64_t filtered = 0;  ///< not one of the selected drones
  std::uint64_t written = 0;   ///< stored in the file
  /// Samples the writers sent that never reached the recorder: gaps in each writer's sequence
  /// numbers, per drone (a sequence that goes back is a restarted writer, not a loss). Not
  /// counted for tofpilot/command and tofpilot/estop, whose senders number their commands
  /// each their own way, nor for tofpilot/decision (its frame_seq is the frame's).
  std::uint64_t missed = 0;
};

/// A recording or replay that cannot be done as asked: an unknown topic name (listing the
/// known ones), a file without the channel a replay needs.
class RecordingError : public Error {
 public:
  using Error::Error;
};

/// Subscribes raw to the topics and writes every sample to an MCAP file from its own thread.
class Recorder {
 public:
  /// Creates the file and the readers. @throws mcap::McapError, dds::DdsError,
  /// RecordingError (an unknown topic name, listing the known ones).
  explicit Recorder(RecorderOptions options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  /// Stops the readers, writes what is queued and closes the file (summary, footer).
  void stop();
  /// Per topic, so far.
  [[nodiscard]] std::map<std::string, TopicCounts> counts() const;
  [[nodiscard]] mcap::WriterStats writer_stats() const;
  /// Writers each topic's reader is matched with (its side of discovery: samples from a writer
  /// count only once it is matched here).
  [[nodiscard]] std::map<std::string, std::uint32_t> matched_writers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ReplayOptions {
  std::filesystem::path path;
  double rate = 1.0;                ///< simulated seconds per wall second; 0 = as fast as possible
  std::vector<std::string> topics;  ///< empty: every channel
  bool loop = false;
  std::optional<double> start_s;  ///< from the first message's log time
  std::optional<double> end_s;
  std::chrono::milliseconds wait_for_subscribers{3000};  ///< before the first message
  /// After the first subscriber matched: discovery is two-sided, and the subscriber may see
  /// the replayer up to one participant announcement (1 s) later; until then it drops samples.
  std::chrono::milliseconds settle{1000};
  dds::ParticipantConfig participant;
  std::atomic<bool>* stop = nullptr;            ///< set (e.g. by a signal) to stop early
  std::function<void(const std::string&)> log;  ///< progress lines; may be empty
};

struct ReplayReport {
  std::map<std::string, std::uint64_t> published;  ///< per topic
  std::map<std::string, std::uint64_t> rejected;   ///< malformed payloads, per topic
  std::vector<std::string> skipped_channels;       ///< why, one line each
  std::vector<mcap::Problem> file_problems;
  std::uint64_t messages_lost_in_file = 0;
  double duration_s = 0;  ///< wall time spent publishing
  std::uint32_t loops = 0;
  [[nodiscard]] bool complete() const noexcept;  ///< nothing skipped, rejected or lost
};

/// Republishes a recording with its original timing (scaled by rate) and QoS.
/// @throws mcap::McapError (unreadable file), dds::DdsError.
ReplayReport replay(const ReplayOptions& options);

}  // namespace tofpilot::ground
