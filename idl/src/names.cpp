// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/idl/messages.hpp"
#include "tofpilot/idl/topics.hpp"

namespace tofpilot::idl {
namespace {

template <typename E, std::size_t N>
std::string_view name_of(E v, const std::array<std::string_view, N>& names) noexcept {
  const auto i = static_cast<std::size_t>(v);
  return i < N ? names[i] : std::string_view("?");
}

}  // namespace

std::string_view to_string(Sensor v) noexcept {
  return name_of(v, std::array<std::string_view, 2>{"front", "back"});
}
std::string_view to_string(FlightMode v) noexcept {
  return name_of(v, std::array<std::string_view, 6>{"landed", "taking_off", "flying", "landing",
                                                    "crashed", "stopped"});
}
std::string_view to_string(BatteryState v) noexcept {
  return name_of(v, std::array<std::string_view, 5>{"on_battery", "charging", "charged",
                                                    "low_power", "shutdown"});
}
std::string_view to_string(PositionFrame v) noexcept {
  return name_of(v, std::array<std::string_view, 3>{"unknown", "odometry", "world"});
}
std::string_view to_string(CommandMode v) noexcept {
  return name_of(v, std::array<std::string_view, 6>{"idle", "take_off", "velocity", "land",
                                                    "emergency_stop", "reset_estop"});
}
std::string_view to_string(DecisionBranch v) noexcept {
  return name_of(v, std::array<std::string_view, 11>{
                        "no_target", "fear", "ground", "ceiling", "danger_stop", "danger_slow",
                        "danger_medium", "caution_stop", "caution_move", "outer", "far"});
}
std::string_view to_string(LinkKind v) noexcept {
  return name_of(v, std::array<std::string_view, 3>{"radio", "udp", "simulator"});
}
std::string_view to_string(ClockPacing v) noexcept {
  return name_of(v, std::array<std::string_view, 3>{"lockstep", "paced", "finished"});
}
std::string_view to_string(LinkState v) noexcept {
  return name_of(v, std::array<std::string_view, 3>{"connecting", "connected", "unreachable"});
}
std::string_view to_string(QosProfile p) noexcept {
  return name_of(
      p, std::array<std::string_view, 5>{"sensor", "command", "state", "decision", "estop"});
}
std::string_view to_string(MessageKind k) noexcept {
  return name_of(k, std::array<std::string_view, 6>{"DepthFrame", "DroneState", "Command",
                                                    "AvoidanceDecision", "LinkStatus", "SimClock"});
}

}  // namespace tofpilot::idl
