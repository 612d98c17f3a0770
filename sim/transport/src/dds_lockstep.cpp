// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/transport/dds_lockstep.hpp"

#include <algorithm>
#include <map>
#include <thread>

namespace tofpilot::sim {

using Clock = std::chrono::steady_clock;

DdsLockstepController::DdsLockstepController(const DdsLockstepOptions& options)
    : options_(options) {
  participant_ = dds::Participant::create(options_.dds);
  states_ = participant_->create_writer<idl::DroneState>();
  frames_ = participant_->create_writer<idl::DepthFrame>();
  own_ = std::make_unique<OwnCommands>(*participant_, options_.takeoff, options_.takeoff_height_m);
  commands_ = participant_->create_reader<idl::Command>();
  estop_ = std::make_unique<dds::EstopInbox>(options_.dds);
}

DdsLockstepController::~DdsLockstepController() {
  estop_.reset();
  commands_.reset();
  own_.reset();
  frames_.reset();
  states_.reset();
  participant_.reset();
}

bool DdsLockstepController::wait_for_peer(std::chrono::milliseconds timeout,
                                          std::uint32_t readers) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (frames_->status().matched >= readers && states_->status().matched >= readers &&
        commands_->status().matched >= 1) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

void DdsLockstepController::exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                                     std::vector<idl::Command>* commands) {
  // An emergency stop or its reset first, before any setpoint of this tick.
  for (const idl::Command& c : estop_->take()) commands->push_back(c);
  // States first, then frames: the avoidance side decides a frame with the state sent before.
  std::vector<const idl::DepthFrame*> sent;
  bool took_off = false;
  for (const DroneUplink& up : uplinks) {
    if (!up.state) continue;
    states_->write(*up.state);
    took_off = own_->take_off_new(*up.state, now_ns, commands) || took_off;
  }
  if (took_off) {
    // The avoidance side restarts its core and flight timer on a take-off: it must have it
    // before any frame of that flight, or the reset lands mid-flight (a different flight).
    // Once per drone; a reader that never gets it (matched late) just starts fresh anyway.
    own_->flush(options_.give_up_after);
  }
  for (const DroneUplink& up : uplinks) {
    if (!up.depth) continue;
    frames_->write(*up.depth);
    sent.push_back(up.depth);
    ++counters_.frames_sent;
  }

  // Wait for every frame's answer (matched by drone and stamp); resend frames that the
  // best-effort topic may have lost; apply the answers in uplink order, others as they come.
  std::map<std::uint16_t, std::vector<idl::Command>> answers;
  std::vector<idl::Command> others;
  const auto start = Clock::now();
  auto last_send = start;
  for (;;) {
    in_.clear();
    commands_->take(&in_);
    for (const idl::Command& c : in_) {
      if (c.source_id == kSimulatorSource) continue;  // our own take-offs
      // A reset only from tofpilot/estop (a delayed copy here would clear a newer stop).
      if (c.mode == idl::CommandMode::kResetEmergencyStop) continue;
      const bool answers_a_frame =
          std::any_of(sent.begin(), sent.end(), [&](const idl::DepthFrame* f) {
            return f->drone_id == c.drone_id && f->drone_stamp_ns == c.stamp_ns;
          });
      (answers_a_frame ? answers[c.drone_id] : others).push_back(c);
    }
    const bool all = std::all_of(sent.begin(), sent.end(), [&](const idl::DepthFrame* f) {
      return answers.count(f->drone_id) != 0;
    });
    if (all) break;
    const auto now = Clock::now();
    if (now - start > options_.give_up_after) {
      for (const idl::DepthFrame* f : sent) {
        if (answers.count(f->drone_id) == 0) ++counters_.frames_unanswered;
      }
      break;
    }
    if (now - last_send > options_.resend_after) {
      for (const idl::DepthFrame* f : sent) {
        if (answers.count(f->drone_id) == 0) {
          frames_->write(*f);
          ++counters_.frames_resent;
        }
      }
      last_send = now;
    }
    commands_->wait(std::chrono::milliseconds(2));
  }
  for (const idl::DepthFrame* f : sent) {
    const auto it = answers.find(f->drone_id);
    if (it == answers.end()) continue;
    for (const idl::Command& c : it->second) {
      if (c.mode == idl::CommandMode::kIdle) continue;  // "nothing to say"
      commands->push_back(c);
      ++counters_.commands_applied;
    }
    answers.erase(it);  // a repeated answer is applied once
  }
  for (const idl::Command& c : others) {
    if (c.mode == idl::CommandMode::kIdle) continue;
    commands->push_back(c);
    ++counters_.commands_applied;
  }
}

}  // namespace tofpilot::sim
