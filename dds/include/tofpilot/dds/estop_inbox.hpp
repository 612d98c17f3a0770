// SPDX-License-Identifier: Apache-2.0
// The receiving end of the emergency stop, for every participant that flies drones (the
// simulator, the bridge). tofpilot/estop carries only stops and resets; this reader sits on a
// participant of its own, so that it has its own sockets and receive threads: a flood of
// tofpilot/command (measured: 4 x `topic pub -r 100000` delayed a stop by 1.1 s when it shared
// the command reader's participant) does not queue the stop behind it.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "tofpilot/dds/participant.hpp"

namespace tofpilot::dds {

class EstopInbox {
 public:
  /// Joins `config`'s domain and scope with a participant named "<config.name> (estop)".
  /// @throws DdsError.
  explicit EstopInbox(const ParticipantConfig& config);
  ~EstopInbox();
  EstopInbox(const EstopInbox&) = delete;
  EstopInbox& operator=(const EstopInbox&) = delete;

  /// Stops and resets received since the last call, per drone in arrival order. Bounded: a
  /// repeat of a drone's last command is not stored again, and at most 8 per drone are kept
  /// (the oldest go first; the newest, which decides, stays).
  std::vector<idl::Command> take();
  /// Instead of take(): `f` runs on the middleware's thread for every stop or reset, first for
  /// those that arrived before the call (in order).
  void on_command(std::function<void(const idl::Command&)> f);
  /// Samples on the topic that were neither a stop nor a reset from the ground (source 0):
  /// dropped and counted.
  [[nodiscard]] std::uint64_t refused() const;

 private:
  void received(const idl::Command& c);

  std::unique_ptr<Participant> participant_;
  std::unique_ptr<Reader<idl::Command>> reader_;
  std::mutex forward_mutex_;  // held while handing commands to forward_, for their order
  mutable std::mutex mutex_;
  std::map<std::uint16_t, std::deque<idl::Command>> pending_;
  std::function<void(const idl::Command&)> forward_;
  std::uint64_t refused_ = 0;
};

}  // namespace tofpilot::dds
