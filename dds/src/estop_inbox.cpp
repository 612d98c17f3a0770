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
  if (c.mode != idl::CommandMode::kEmergencyStop &&
      c.mode != idl::CommandMode::kResetEmergencyStop) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++refused_;
    return;
  }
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
  const std::lock_guard<std::mutex> lock(mutex_);
  forward_ = std::move(f);
}

std::uint64_t EstopInbox::refused() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return refused_;
}

}  // namespace tofpilot::dds
