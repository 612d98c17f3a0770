// SPDX-License-Identifier: Apache-2.0
// Vendor-neutral C++ forms of the IDL messages (idl/tofpilot/msg/*.idl). Components use these;
// only the DDS layer sees the generated vendor types. Field meanings and units: the IDL files.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "tofpilot/idl/message_fields.hpp"

namespace tofpilot::idl {

enum class Sensor : std::uint8_t { kFront = 0, kBack = 1 };
enum class FlightMode : std::uint8_t {
  kLanded = 0,
  kTakingOff = 1,
  kFlying = 2,
  kLanding = 3,
  kCrashed = 4,
  /// The emergency stop is latched: motors off (falling, or on the floor), and nothing but an
  /// explicit reset from the ground (CommandMode::kResetEmergencyStop) makes it fly again.
  kStopped = 5
};
/// Which frame DroneState.position_m is in: what says whether two drones' positions can be
/// compared (the swarm guard keeps drones apart only in a shared frame).
enum class PositionFrame : std::uint8_t {
  kUnknown = 0,   ///< not said (a drone of unknown decks, a publisher that does not know)
  kOdometry = 1,  ///< the drone's own estimate from where it started (flow deck): it drifts,
                  ///< and another drone's odometry is a different frame
  kWorld = 2,     ///< one frame shared by every drone: Lighthouse, UWB, motion capture, or the
                  ///< simulator's world
};
enum class BatteryState : std::uint8_t {
  kOnBattery = 0,
  kCharging = 1,
  kCharged = 2,
  kLowPower = 3,
  kShutdown = 4
};
enum class CommandMode : std::uint8_t {
  kIdle = 0,
  kTakeOff = 1,
  kVelocity = 2,
  kLand = 3,
  kEmergencyStop = 4,
  /// Clears a latched emergency stop (source 0, the ground, only; the drone must be on the
  /// floor): the drone is landed again and may take off after a take-off command.
  kResetEmergencyStop = 5
};
/// Command.source_id: who commands (docs/topics.md, command conventions).
namespace command_source {
inline constexpr std::uint16_t kGround = 0;     ///< the ground station
inline constexpr std::uint16_t kAvoid = 1;      ///< the avoidance core (`tofpilot avoid`)
inline constexpr std::uint16_t kSimulator = 2;  ///< the simulator taking off its own drones
inline constexpr std::uint16_t kTool = 3;       ///< tools (`tofpilot topic pub`)
}  // namespace command_source
enum class DecisionBranch : std::uint8_t {
  kNoTarget = 0,
  kFear,
  kGround,
  kCeiling,
  kDangerStop,
  kDangerSlow,
  kDangerMedium,
  kCautionStop,
  kCautionMove,
  kOuter,
  kFar
};
enum class LinkKind : std::uint8_t { kRadio = 0, kUdp = 1, kSimulator = 2 };
enum class ClockPacing : std::uint8_t { kLockstep = 0, kPaced = 1, kFinished = 2 };
enum class LinkState : std::uint8_t { kConnecting = 0, kConnected = 1, kUnreachable = 2 };

/// Number of named values of each enum (valid values are 0..count-1).
template <typename E>
constexpr std::uint8_t enum_count() noexcept;
template <>
constexpr std::uint8_t enum_count<Sensor>() noexcept {
  return 2;
}
template <>
constexpr std::uint8_t enum_count<FlightMode>() noexcept {
  return 6;
}
template <>
constexpr std::uint8_t enum_count<PositionFrame>() noexcept {
  return 3;
}
template <>
constexpr std::uint8_t enum_count<BatteryState>() noexcept {
  return 5;
}
template <>
constexpr std::uint8_t enum_count<CommandMode>() noexcept {
  return 6;
}
template <>
constexpr std::uint8_t enum_count<DecisionBranch>() noexcept {
  return 11;
}
template <>
constexpr std::uint8_t enum_count<LinkKind>() noexcept {
  return 3;
}
template <>
constexpr std::uint8_t enum_count<ClockPacing>() noexcept {
  return 3;
}
template <>
constexpr std::uint8_t enum_count<LinkState>() noexcept {
  return 3;
}

/// Stable lower-case names ("flying", "take_off", ...), for the topic tools; "?" if out of range.
std::string_view to_string(Sensor v) noexcept;
std::string_view to_string(FlightMode v) noexcept;
std::string_view to_string(BatteryState v) noexcept;
std::string_view to_string(PositionFrame v) noexcept;
std::string_view to_string(CommandMode v) noexcept;
std::string_view to_string(DecisionBranch v) noexcept;
std::string_view to_string(LinkKind v) noexcept;
std::string_view to_string(ClockPacing v) noexcept;
std::string_view to_string(LinkState v) noexcept;

#define TOFPILOT_NEUTRAL_FIELD(type, name) type name{};
#define TOFPILOT_NEUTRAL_ENUM(type, name) type name{};
#define TOFPILOT_NEUTRAL_ARRAY(type, name, size) std::array<type, size> name{};
#define TOFPILOT_NEUTRAL_STRUCT(Name, snake, FIELDS)                              \
  struct Name {                                                                   \
    FIELDS(TOFPILOT_NEUTRAL_FIELD, TOFPILOT_NEUTRAL_ENUM, TOFPILOT_NEUTRAL_ARRAY) \
    friend bool operator==(const Name&, const Name&) = default;                   \
  };
TOFPILOT_MESSAGES(TOFPILOT_NEUTRAL_STRUCT)
#undef TOFPILOT_NEUTRAL_STRUCT
#undef TOFPILOT_NEUTRAL_ARRAY
#undef TOFPILOT_NEUTRAL_ENUM
#undef TOFPILOT_NEUTRAL_FIELD

}  // namespace tofpilot::idl
