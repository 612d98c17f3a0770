// SPDX-License-Identifier: Apache-2.0
// The simulator's DDS side in lockstep: a Controller that publishes each tick's DroneState and
// DepthFrame samples and, for every frame, waits for the one command the avoidance participant
// answers it with (`tofpilot avoid --lockstep`), so the flight is the same at any speed.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "tofpilot/dds/estop_inbox.hpp"
#include "tofpilot/dds/participant.hpp"
#include "tofpilot/sim/controller.hpp"
#include "tofpilot/sim/transport/dds_paced.hpp"

namespace tofpilot::sim {

struct DdsLockstepOptions {
  dds::ParticipantConfig dds{};
  /// Take off every drone seen landed at its first state (source 2, the simulator), as the
  /// paper's app does by itself; the avoidance participant then needs no --auto-takeoff.
  bool takeoff = true;
  float takeoff_height_m = 0.6f;
  /// Wall time to wait for a frame's answer before sending the frame again (best-effort topic).
  std::chrono::milliseconds resend_after{100};
  /// Wall time after which a frame counts as unanswered and the simulation moves on.
  std::chrono::milliseconds give_up_after{3000};
};

class DdsLockstepController final : public Controller {
 public:
  /// @throws dds::DdsError when the participant or an endpoint cannot be created.
  explicit DdsLockstepController(const DdsLockstepOptions& options);
  ~DdsLockstepController() override;
  /// Blocks until a command writer and `readers` frame and state readers are matched (an
  /// avoidance participant, plus e.g. a recorder), at most `timeout`. False on timeout.
  bool wait_for_peer(std::chrono::milliseconds timeout, std::uint32_t readers = 1);
  void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                std::vector<idl::Command>* commands) override;

  struct Counters {
    std::uint64_t frames_sent = 0;
    std::uint64_t frames_resent = 0;
    std::uint64_t frames_unanswered = 0;  ///< gave up waiting
    std::uint64_t commands_applied = 0;
  };
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  /// Waits (bounded) until the readers acknowledged the last states: call before leaving.
  void flush(std::chrono::milliseconds timeout) {
    states_->wait_for_acknowledgments(timeout);
    own_->flush(timeout);
  }
  /// For the serve command's other topics (truth, clock): one participant per process.
  [[nodiscard]] dds::Participant& participant() noexcept { return *participant_; }

 private:
  DdsLockstepOptions options_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<idl::DroneState>> states_;
  std::unique_ptr<dds::Writer<idl::DepthFrame>> frames_;
  std::unique_ptr<OwnCommands> own_;
  std::unique_ptr<dds::Reader<idl::Command>> commands_;
  std::unique_ptr<dds::EstopInbox> estop_;  ///< tofpilot/estop, applied before anything else
  std::vector<idl::Command> in_;
  Counters counters_;
};

}  // namespace tofpilot::sim
