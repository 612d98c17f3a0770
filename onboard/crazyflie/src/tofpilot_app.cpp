// SPDX-License-Identifier: Apache-2.0
// tofpilot on the Crazyflie: an app for crazyflie-firmware's out-of-tree app build (README.md).
// Reads the VL53L5CX through ST's driver at 15 Hz (8x8), streams every frame on the app channel
// in our framing (docs/crtp-tof-framing.md: the bytes the bridge and the simulator use), and,
// with param tofpilot.runCore = 1, runs the avoidance core on board with the paper's
// parameters, commanding hover setpoints at priority 3 (above CRTP setpoints from the ground,
// as the original app did). Static storage only: no heap, no exceptions, no RTTI.
#include "tofpilot_firmware.h"

#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/protocol/tof_framing.hpp"

namespace {

using tofpilot::protocol::CrtpPacket;
using tofpilot::protocol::TofFrameData;

constexpr std::uint8_t kRangingHz = 15;
constexpr std::uint32_t kPollMs = 5;

VL53L5CX_Configuration g_sensor{};
VL53L5CX_ResultsData g_results{};
tofpilot::onboard::AvoidanceCore g_core{};  // the paper's parameters (AvoidanceParams{})
tofpilot::onboard::FrameDecision g_decision{};
std::array<CrtpPacket, tofpilot::protocol::kTofMaxChunks> g_chunks{};
TofFrameData g_wire{};

std::uint8_t g_stream_tof = 1;  // param tofpilot.streamTof
std::uint8_t g_run_core = 0;    // param tofpilot.runCore
std::uint8_t g_seq = 0;
std::uint8_t g_sensor_ok = 0;  // log tofpilot.sensorOk
float g_cmd_vx = 0.0f;         // log tofpilot.cmdVx: what the core asked for
std::uint32_t g_sent_drops = 0;

bool start_sensor() {
  if (vl53l5cx_init(&g_sensor) != VL53L5CX_STATUS_OK) return false;
  if (vl53l5cx_set_resolution(&g_sensor, VL53L5CX_RESOLUTION_8X8) != VL53L5CX_STATUS_OK) {
    return false;
  }
  if (vl53l5cx_set_ranging_frequency_hz(&g_sensor, kRangingHz) != VL53L5CX_STATUS_OK) return false;
  return vl53l5cx_start_ranging(&g_sensor) == VL53L5CX_STATUS_OK;
}

void stream_frame() {
  const std::size_t n = tofpilot::protocol::encode_tof_frame(g_wire, g_seq++, g_chunks);
  for (std::size_t i = 0; i < n; ++i) {
    // The packet as the app channel carries it: the payload only (the firmware adds the header).
    CrtpPacket& p = g_chunks[i];
    if (appchannelSendDataPacket(p.payload.data(), p.size) == 0) ++g_sent_drops;  // queue full
  }
}

void fly_on_board() {
  tofpilot::onboard::DepthFrame frame{};
  frame.resolution = tofpilot::onboard::Resolution::k8x8;
  frame.distance_mm = g_wire.distance_mm;
  frame.status = g_wire.status;
  frame.nb_target = g_wire.nb_target;
  g_core.step(frame, &g_decision);
  const auto& sp = g_decision.setpoint;
  setpoint_t s{};
  s.mode.x = modeVelocity;
  s.mode.y = modeVelocity;
  s.velocity.x = sp.vx_mps;
  s.velocity.y = sp.vy_mps;
  s.velocity_body = true;
  s.mode.z = modeAbs;
  s.position.z = sp.z_m;
  s.mode.yaw = modeVelocity;
  s.attitudeRate.yaw = sp.yaw_rate_dps;  // counter-clockwise positive, as the core's
  g_cmd_vx = sp.vx_mps;
  commanderSetSetpoint(&s, COMMANDER_PRIORITY_EXTRX);
}

}  // namespace

extern "C" void appMain() {
  g_sensor_ok = start_sensor() ? 1 : 0;
  bool flying_core = false;
  TickType_t last = xTaskGetTickCount();
  for (;;) {
    vTaskDelayUntil(&last, M2T(kPollMs));
    if (g_sensor_ok == 0) continue;
    std::uint8_t ready = 0;
    if (vl53l5cx_check_data_ready(&g_sensor, &ready) != VL53L5CX_STATUS_OK || ready == 0) continue;
    if (vl53l5cx_get_ranging_data(&g_sensor, &g_results) != VL53L5CX_STATUS_OK) continue;
    g_wire.resolution = 8;
    g_wire.sensor = 0;
    g_wire.drone_ms = T2M(xTaskGetTickCount());
    for (std::size_t z = 0; z < 64; ++z) {
      g_wire.distance_mm[z] = g_results.distance_mm[z];
      g_wire.status[z] = g_results.target_status[z];
      g_wire.nb_target[z] = g_results.nb_target_detected[z] > 0 ? 1 : 0;
    }
    if (g_stream_tof != 0) stream_frame();
    if (g_run_core != 0) {
      if (!flying_core) g_core.reset();  // a new on-board flight starts as after take-off
      flying_core = true;
      fly_on_board();
    } else if (flying_core) {
      flying_core = false;
      commanderNotifySetpointsStop(0);  // hand the commander back to the ground
    }
  }
}

LOG_GROUP_START(tofpilot)
LOG_ADD(LOG_UINT8, sensorOk, &g_sensor_ok)
LOG_ADD(LOG_FLOAT, cmdVx, &g_cmd_vx)
LOG_GROUP_STOP(tofpilot)

PARAM_GROUP_START(tofpilot)
PARAM_ADD(PARAM_UINT8, streamTof, &g_stream_tof)
PARAM_ADD(PARAM_UINT8, runCore, &g_run_core)
PARAM_GROUP_STOP(tofpilot)
