// SPDX-License-Identifier: Apache-2.0
// The fields of every message, listed once, in IDL order. FIELD(type, name) is a scalar,
// ENUM(enum_type, name) a uint8 field with named values, ARRAY(type, name, size) a fixed array.
// Expanded into the vendor-neutral structs (messages.hpp) and into both vendors' converters;
// idl_fields_test checks these lists against idl/tofpilot/msg/*.idl.
#pragma once

#define TOFPILOT_DEPTH_FRAME_FIELDS(FIELD, ENUM, ARRAY) \
  FIELD(std::uint16_t, drone_id)                        \
  ENUM(Sensor, sensor)                                  \
  FIELD(std::uint8_t, resolution)                       \
  FIELD(std::uint32_t, seq)                             \
  FIELD(std::uint64_t, drone_stamp_ns)                  \
  FIELD(std::uint64_t, host_stamp_ns)                   \
  ARRAY(std::int16_t, distance_mm, 64)                  \
  ARRAY(std::uint8_t, nb_target, 64)                    \
  ARRAY(std::uint8_t, status, 64)

#define TOFPILOT_DRONE_STATE_FIELDS(FIELD, ENUM, ARRAY) \
  FIELD(std::uint16_t, drone_id)                        \
  ENUM(FlightMode, flight_mode)                         \
  ENUM(BatteryState, battery_state)                     \
  ENUM(PositionFrame, position_frame)                   \
  FIELD(std::uint32_t, seq)                             \
  FIELD(std::uint64_t, stamp_ns)                        \
  ARRAY(float, position_m, 3)                           \
  ARRAY(float, velocity_mps, 3)                         \
  ARRAY(float, body_velocity_mps, 3)                    \
  FIELD(float, roll_deg)                                \
  FIELD(float, pitch_deg)                               \
  FIELD(float, yaw_deg)                                 \
  FIELD(float, battery_v)

#define TOFPILOT_COMMAND_FIELDS(FIELD, ENUM, ARRAY) \
  FIELD(std::uint16_t, drone_id)                    \
  ENUM(CommandMode, mode)                           \
  FIELD(std::uint16_t, source_id)                   \
  FIELD(std::uint32_t, sender)                      \
  FIELD(std::uint32_t, seq)                         \
  FIELD(std::uint64_t, stamp_ns)                    \
  FIELD(float, vx_mps)                              \
  FIELD(float, vy_mps)                              \
  FIELD(float, yaw_rate_dps)                        \
  FIELD(float, z_m)

#define TOFPILOT_AVOIDANCE_DECISION_FIELDS(FIELD, ENUM, ARRAY) \
  FIELD(std::uint16_t, drone_id)                               \
  ENUM(DecisionBranch, branch)                                 \
  FIELD(std::uint8_t, group_count)                             \
  FIELD(bool, has_target)                                      \
  FIELD(bool, dead_end)                                        \
  FIELD(std::uint8_t, target_pixels)                           \
  FIELD(std::uint8_t, target_top_row)                          \
  FIELD(std::uint8_t, target_bottom_row)                       \
  FIELD(std::uint8_t, target_left_col)                         \
  FIELD(std::uint8_t, target_right_col)                        \
  FIELD(std::int16_t, target_min_distance_mm)                  \
  FIELD(std::uint32_t, frame_seq)                              \
  FIELD(std::uint64_t, stamp_ns)                               \
  FIELD(float, target_mean_row)                                \
  FIELD(float, target_mean_col)                                \
  FIELD(float, cmd_vx)                                         \
  FIELD(float, cmd_vz)                                         \
  FIELD(float, cmd_turn_raw)                                   \
  FIELD(float, cmd_turn_out)                                   \
  FIELD(float, sp_vx_mps)                                      \
  FIELD(float, sp_vy_mps)                                      \
  FIELD(float, sp_z_m)                                         \
  FIELD(float, sp_yaw_rate_dps)

#define TOFPILOT_LINK_STATUS_FIELDS(FIELD, ENUM, ARRAY) \
  FIELD(std::uint16_t, drone_id)                        \
  ENUM(LinkKind, link_kind)                             \
  FIELD(std::uint8_t, quality_pct)                      \
  FIELD(std::uint32_t, seq)                             \
  FIELD(std::uint64_t, stamp_ns)                        \
  FIELD(std::uint32_t, tx_packets)                      \
  FIELD(std::uint32_t, rx_packets)                      \
  FIELD(std::uint32_t, lost_packets)                    \
  FIELD(float, tx_rate_hz)                              \
  FIELD(float, rx_rate_hz)                              \
  FIELD(float, loss_pct)                                \
  FIELD(float, latency_ms)                              \
  ENUM(LinkState, link_state)                           \
  FIELD(std::uint8_t, protocol_version)                 \
  FIELD(std::uint32_t, reconnects)                      \
  FIELD(std::uint32_t, bad_packets)                     \
  FIELD(std::uint32_t, unknown_packets)                 \
  FIELD(std::uint32_t, toc_crc_mismatches)              \
  FIELD(std::uint32_t, unknown_log_blocks)              \
  FIELD(std::uint32_t, tof_frames)                      \
  FIELD(std::uint32_t, tof_frames_lost)                 \
  FIELD(std::uint32_t, tof_chunks_bad)                  \
  FIELD(std::int64_t, clock_offset_ns)

#define TOFPILOT_SIM_CLOCK_FIELDS(FIELD, ENUM, ARRAY) \
  FIELD(std::uint16_t, drone_id)                      \
  ENUM(ClockPacing, pacing)                           \
  FIELD(std::uint16_t, drone_count)                   \
  FIELD(std::uint32_t, seq)                           \
  FIELD(std::uint64_t, sim_time_ns)                   \
  FIELD(std::uint64_t, wall_stamp_ns)                 \
  FIELD(float, rate)

// Every message: X(CppName, snake_name, FIELDS-macro).
#define TOFPILOT_MESSAGES(X)                                                   \
  X(DepthFrame, depth_frame, TOFPILOT_DEPTH_FRAME_FIELDS)                      \
  X(DroneState, drone_state, TOFPILOT_DRONE_STATE_FIELDS)                      \
  X(Command, command, TOFPILOT_COMMAND_FIELDS)                                 \
  X(AvoidanceDecision, avoidance_decision, TOFPILOT_AVOIDANCE_DECISION_FIELDS) \
  X(LinkStatus, link_status, TOFPILOT_LINK_STATUS_FIELDS)                      \
  X(SimClock, sim_clock, TOFPILOT_SIM_CLOCK_FIELDS)
