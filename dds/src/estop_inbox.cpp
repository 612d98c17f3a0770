// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/dds/estop_inbox.hpp"

namespace tofpilot::dds {

EstopInbox::EstopInbox(const ParticipantConfig& config) {
  ParticipantConfig own = config;
  own.name += " (estop)";
  participant_ = Participant::create(own);
  ReaderOptions options;
  options.topic = "tofpilot/estop";
  reader_ = participant_->create_reader<idl::Command>(options);
  reader_->on_sample([this](const idl::Command& c) { received(c); });
}

EstopInbox::~EstopInbox() {
  reader_.reset();  // the listener first: it uses the members
  participant_.reset();
}

void EstopInbox::received(const idl::Command& c) {
  // A stop from anyone; a reset only from the ground (source 0).
  const bool stop = c.mode == idl::CommandMode::kEmergencyStop;
  const bool reset = c.mode == idl::CommandMode::kResetEmergencyStop &&
                     c.source_id == idl::command_source::kGround;
  if (!stop && !reset) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++refused_;
    return;
  }
  // forward_mutex_ keeps the order: what on_command() hands over first goes first.
  const std::lock_guard<std::mutex> order(forward_mutex_);
  std::function<void(const idl::Command&)> forward;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (forward_) {
      forward = forward_;
    } else {
      auto& q = pending_[c.drone_id];
      if (q.empty() || q.back().mode != c.mode) q.push_back(c);
      if (q.size() > 8) q.pop_front();
    }
  }
  if (forward) forward(c);
}

std::vector<idl::Command> EstopInbox::take() {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<idl::Command> out;
  for (auto& [id, q] : pending_) out.insert(out.end(), q.begin(), q.end());
  pending_.clear();
  return out;
}

void EstopInbox::on_command(std::function<void(const idl::Command&)> f) {
  // What arrived before (a stop in the first moments) is handed over first, in order.
  const std::lock_guard<std::mutex> order(forward_mutex_);
  std::vector<idl::Command> earlier;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    forward_ = f;
    for (auto& [id, q] : pending_) earlier.insert(earlier.end(), q.begin(), q.end());
    pending_.clear();
  }
  if (f) {
    for (const idl::Command& c : earlier) f(c);
  }
}

std::uint64_t EstopInbox::refused() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return refused_;
}

}  // namespace tofpilot::dds
