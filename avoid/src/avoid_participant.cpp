// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/avoid/avoid_participant.hpp"

#include <random>

namespace tofpilot::avoid {

namespace {

AvoidServiceConfig with_random_sender(AvoidServiceConfig config) {
  std::random_device entropy;
  while (config.sender == 0) config.sender = entropy();
  return config;
}

}  // namespace

AvoidParticipant::AvoidParticipant(const AvoidParticipantOptions& options, std::ostream* log)
    : options_(options), log_(log), service_(with_random_sender(options.service)) {
  participant_ = dds::Participant::create(options_.dds);
  // The command topic, which anyone may flood, on a participant of its own: its own sockets
  // and receive threads, so that a flood does not delay the depth frames and states.
  dds::ParticipantConfig commands_config = options_.dds;
  commands_config.name += " (commands)";
  commands_participant_ = dds::Participant::create(commands_config);
  depth_ = participant_->create_reader<idl::DepthFrame>();
  state_ = participant_->create_reader<idl::DroneState>();
  ground_ = commands_participant_->create_reader<idl::Command>();
  command_ = participant_->create_writer<idl::Command>();
  decision_ = participant_->create_writer<idl::AvoidanceDecision>();
}

AvoidParticipant::~AvoidParticipant() {
  // Endpoints before the participant (the DDS layer's rule).
  decision_.reset();
  command_.reset();
  ground_.reset();
  state_.reset();
  depth_.reset();
  commands_participant_.reset();
  participant_.reset();
}

std::size_t AvoidParticipant::spin_once(std::chrono::milliseconds timeout) {
  depth_->wait(timeout);
  states_in_.clear();
  commands_in_.clear();
  frames_in_.clear();
  // States before frames: a frame is decided with the flight mode and battery sent before it.
  state_->take(&states_in_);
  ground_->take(&commands_in_);
  depth_->take(&frames_in_);
  out_.clear();
  for (const auto& s : states_in_) {
    if (wanted(s.drone_id)) {
      service_.on_state(s, &out_);
    } else {
      service_.observe_state(s);  // not ours, but ours keep away from it
    }
  }
  for (const auto& c : commands_in_) {
    if (wanted(c.drone_id)) service_.on_command(c, &out_);
  }
  for (const auto& f : frames_in_) {
    if (wanted(f.drone_id)) service_.on_depth(f, &out_);
  }
  // A simulator or bridge that leaves (or dies: its lease runs out) is reported; this
  // participant keeps running and picks the drones up again when one comes back.
  const std::uint32_t publishers = depth_->status().matched;
  if (publishers != depth_publishers_) {
    if (publishers == 0) {
      out_.warnings.push_back("no depth publisher any more (simulator or bridge gone): " +
                              std::to_string(service_.drone_count()) +
                              " drone(s) without frames; waiting for one");
    } else if (lost_publishers_) {
      out_.warnings.push_back("a depth publisher is back");
    }
    lost_publishers_ = publishers == 0;
    depth_publishers_ = publishers;
  }
  for (const auto& c : out_.commands) command_->write(c);
  for (const auto& d : out_.decisions) decision_->write(d);
  if (log_) {
    for (const auto& w : out_.warnings) *log_ << "warning: " << w << "\n";
  }
  frames_ += frames_in_.size();
  return frames_in_.size();
}

void AvoidParticipant::run(const std::atomic<bool>& stop) {
  while (!stop) spin_once(std::chrono::milliseconds(50));
}

}  // namespace tofpilot::avoid
