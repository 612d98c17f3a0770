// SPDX-License-Identifier: Apache-2.0
// `tofpilot avoid`: the AvoidService as a DDS participant. Subscribes DepthFrame, DroneState and
// Command (to obey the ground), publishes Command and AvoidanceDecision.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <ostream>
#include <set>

#include "tofpilot/avoid/avoid_service.hpp"
#include "tofpilot/dds/participant.hpp"

namespace tofpilot::avoid {

struct AvoidParticipantOptions {
  dds::ParticipantConfig dds{};
  AvoidServiceConfig service{};
  std::set<std::uint16_t> drones;  ///< empty: every drone seen
};

class AvoidParticipant {
 public:
  /// @throws dds::DdsError when the participant or an endpoint cannot be created.
  explicit AvoidParticipant(const AvoidParticipantOptions& options, std::ostream* log);
  ~AvoidParticipant();
  /// Waits up to `timeout` for frames, then handles everything that arrived (states first,
  /// then commands from others, then frames, each in arrival order) and publishes the answers.
  /// Returns how many depth frames were handled.
  std::size_t spin_once(std::chrono::milliseconds timeout);
  /// spin_once until `stop` is set.
  void run(const std::atomic<bool>& stop);

  [[nodiscard]] const AvoidService& service() const noexcept { return service_; }
  [[nodiscard]] std::uint64_t frames_handled() const noexcept { return frames_; }

 private:
  bool wanted(std::uint16_t drone_id) const noexcept {
    return options_.drones.empty() || options_.drones.count(drone_id) != 0;
  }

  AvoidParticipantOptions options_;
  std::ostream* log_;
  AvoidService service_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Participant> commands_participant_;  ///< tofpilot/command, read
  std::unique_ptr<dds::Reader<idl::DepthFrame>> depth_;
  std::unique_ptr<dds::Reader<idl::DroneState>> state_;
  std::unique_ptr<dds::Reader<idl::Command>> ground_;
  std::unique_ptr<dds::Writer<idl::Command>> command_;
  std::unique_ptr<dds::Writer<idl::AvoidanceDecision>> decision_;
  std::vector<idl::DepthFrame> frames_in_;
  std::vector<idl::DroneState> states_in_;
  std::vector<idl::Command> commands_in_;
  AvoidOutput out_;
  std::uint64_t frames_ = 0;
  std::uint32_t depth_publishers_ = 0;  // matched DepthFrame writers at the last spin
  bool lost_publishers_ = false;        // they all went away (reported)
};

}  // namespace tofpilot::avoid
