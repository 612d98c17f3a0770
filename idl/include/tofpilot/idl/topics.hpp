// SPDX-License-Identifier: Apache-2.0
// The one table of tofpilot topics: DDS topic name, message type, QoS profile, nominal rate.
// Code (the DDS layer, `tofpilot topic`) and docs (docs/topics.md, checked by a test) use it.
// Every topic is keyed by drone_id: one topic carries all drones.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace tofpilot::idl {

/// Which message a topic carries.
enum class MessageKind : std::uint8_t {
  kDepthFrame,
  kDroneState,
  kCommand,
  kAvoidanceDecision,
  kLinkStatus,
  kSimClock
};

/// QoS classes, identical in both vendors (docs/topics.md):
///   sensor   best-effort, volatile, keep-last 4          high-rate streams: newest wins
///   command  reliable, volatile, keep-last 8, deadline 500 ms, automatic liveliness 1 s:
///            a sender that goes silent or dies is detected (the Crazyflie setpoint watchdog
///            is 500 ms)
///   state    reliable, transient-local, keep-last 1       late joiners get the latest value
///   decision best-effort, volatile, keep-last 4
///   estop    reliable, volatile, keep-last 8, no deadline (sent on demand, resent until seen)
enum class QosProfile : std::uint8_t { kSensor, kCommand, kState, kDecision, kEstop };

struct TopicInfo {
  std::string_view name;  ///< DDS topic name
  MessageKind kind;
  std::string_view type_name;  ///< DDS type name, from the IDL module path
  QosProfile qos;
  double nominal_rate_hz;  ///< per drone
  std::string_view description;
};

inline constexpr std::array<TopicInfo, 8> kTopics{{
    {"tofpilot/depth", MessageKind::kDepthFrame, "tofpilot::msg::DepthFrame", QosProfile::kSensor,
     15.0, "multi-zone ToF frames (front/back sensor)"},
    {"tofpilot/state", MessageKind::kDroneState, "tofpilot::msg::DroneState", QosProfile::kState,
     14.3, "estimated pose, velocity, attitude, battery, flight mode"},
    {"tofpilot/command", MessageKind::kCommand, "tofpilot::msg::Command", QosProfile::kCommand,
     15.0, "take off / hover setpoint / land / emergency stop"},
    {"tofpilot/decision", MessageKind::kAvoidanceDecision, "tofpilot::msg::AvoidanceDecision",
     QosProfile::kDecision, 15.0, "what the avoidance core saw and chose for each frame"},
    {"tofpilot/link", MessageKind::kLinkStatus, "tofpilot::msg::LinkStatus", QosProfile::kState,
     1.0, "bridge link: reachable or not, quality, rates, loss, bad input dropped"},
    {"tofpilot/truth", MessageKind::kDroneState, "tofpilot::msg::DroneState", QosProfile::kSensor,
     20.0, "simulator ground truth (same type as state; never read by the avoidance core)"},
    {"tofpilot/clock", MessageKind::kSimClock, "tofpilot::msg::SimClock", QosProfile::kState, 10.0,
     "simulation time (drone_id 0; one sample per 0.1 s simulated)"},
    {"tofpilot/estop", MessageKind::kCommand, "tofpilot::msg::Command", QosProfile::kEstop, 0.0,
     "emergency stop and its reset, on a path of their own that a command flood cannot delay"},
}};

/// The topic of that name, if any.
[[nodiscard]] constexpr std::optional<TopicInfo> find_topic(std::string_view name) noexcept {
  for (const TopicInfo& t : kTopics) {
    if (t.name == name) return t;
  }
  return std::nullopt;
}

/// The default topic of a message kind (the first row carrying it).
[[nodiscard]] constexpr const TopicInfo& topic_of(MessageKind kind) noexcept {
  for (const TopicInfo& t : kTopics) {
    if (t.kind == kind) return t;
  }
  return kTopics[0];  // unreachable: every kind has a topic (static_assert below)
}

static_assert(
    [] {
      for (std::uint8_t k = 0; k < 6; ++k) {
        bool found = false;
        for (const TopicInfo& t : kTopics) found = found || t.kind == static_cast<MessageKind>(k);
        if (!found) return false;
      }
      return true;
    }(),
    "every message kind needs a topic in kTopics");

[[nodiscard]] std::string_view to_string(QosProfile p) noexcept;
[[nodiscard]] std::string_view to_string(MessageKind k) noexcept;

}  // namespace tofpilot::idl
