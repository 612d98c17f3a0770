// SPDX-License-Identifier: Apache-2.0
// The one interface through which the simulator's drones are flown. The drones speak only the
// IDL messages (DepthFrame and DroneState up, Command down), so the same engine is flown by the
// in-process avoidance core (batch runs), by DDS participants and by the radio bridge: a
// transport implements Controller by publishing the uplink and returning what came back.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tofpilot/idl/messages.hpp"

namespace tofpilot::sim {

/// What one drone sent since the previous exchange. Pointers stay valid during the call only.
struct DroneUplink {
  std::uint16_t drone_id = 0;
  const idl::DepthFrame* depth = nullptr;  ///< a new frame, or nullptr
  const idl::DroneState* state = nullptr;  ///< a new state estimate, or nullptr
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Called by the engine at simulation time `now_ns` (from 0 at the start of the run) with
  /// the messages every drone produced at this tick (drones with nothing new are left out).
  /// Append the commands to apply now to `commands` (any drone, any order; they are applied
  /// in order). The engine does not advance until this returns: a lockstep transport blocks
  /// here until its peers answered; a free-running one returns what has arrived.
  virtual void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                        std::vector<idl::Command>* commands) = 0;
};

}  // namespace tofpilot::sim
