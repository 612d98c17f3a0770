// SPDX-License-Identifier: Apache-2.0
// Our declarations of the documented crazyflie-firmware and VL53L5CX ULD API, just enough to
// compile-check onboard/crazyflie/src against (crtp.md §11 for the app channel; the firmware's
// public docs for the commander, log/param and FreeRTOS calls; ST's UM2884 for the driver).
// Names and signatures follow the documentation; layouts of the firmware's own structs are the
// firmware's business: the app only sets the fields by name.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" {

// FreeRTOS
using TickType_t = std::uint32_t;
#define M2T(ms) static_cast<TickType_t>(ms)
#define T2M(ticks) static_cast<std::uint32_t>(ticks)
void vTaskDelay(TickType_t ticks);
void vTaskDelayUntil(TickType_t* previous, TickType_t increment);
TickType_t xTaskGetTickCount(void);

// app_channel.h (APPCHANNEL_MTU = 30; longer buffers are cropped)
#define APPCHANNEL_MTU 30
int appchannelSendDataPacket(void* data, std::size_t length);  // non-blocking
std::size_t appchannelReceiveDataPacket(void* buffer, std::size_t length, int timeout_ms);

// stabilizer_types.h / commander.h: the fields of setpoint_t the app sets
typedef enum { modeDisable = 0, modeAbs, modeVelocity } stab_mode_t;
typedef struct {
  struct {
    stab_mode_t x, y, z, roll, pitch, yaw, quat;
  } mode;
  struct {
    float x, y, z;
  } position;
  struct {
    float x, y, z;
  } velocity;
  struct {
    float roll, pitch, yaw;
  } attitudeRate;
  bool velocity_body;
} setpoint_t;
#define COMMANDER_PRIORITY_EXTRX 3
void commanderSetSetpoint(setpoint_t* setpoint, int priority);
void commanderNotifySetpointsStop(int remainValidMillisecs);

// log.h / param.h: the registration macros (expanded by the firmware into its TOC tables)
#define LOG_UINT8 1
#define LOG_FLOAT 7
#define LOG_GROUP_START(group) static_assert(true, #group);
#define LOG_ADD(type, name, address) static_assert((type) > 0 && (address) != nullptr, #name);
#define LOG_GROUP_STOP(group) static_assert(true, #group);
#define PARAM_UINT8 0x08
#define PARAM_GROUP_START(group) static_assert(true, #group);
#define PARAM_ADD(type, name, address) static_assert((type) >= 0 && (address) != nullptr, #name);
#define PARAM_GROUP_STOP(group) static_assert(true, #group);

// vl53l5cx_api.h (ST ULD driver)
#define VL53L5CX_RESOLUTION_8X8 64U
#define VL53L5CX_NB_TARGET_PER_ZONE 1U
#define VL53L5CX_STATUS_OK 0U
typedef struct {
  std::uint16_t address;
} VL53L5CX_Platform;
typedef struct {
  VL53L5CX_Platform platform;
} VL53L5CX_Configuration;
typedef struct {
  std::int8_t silicon_temp_degc;
  std::uint8_t nb_target_detected[64];
  std::int16_t distance_mm[64 * VL53L5CX_NB_TARGET_PER_ZONE];
  std::uint8_t target_status[64 * VL53L5CX_NB_TARGET_PER_ZONE];
} VL53L5CX_ResultsData;
std::uint8_t vl53l5cx_init(VL53L5CX_Configuration* dev);
std::uint8_t vl53l5cx_set_resolution(VL53L5CX_Configuration* dev, std::uint8_t resolution);
std::uint8_t vl53l5cx_set_ranging_frequency_hz(VL53L5CX_Configuration* dev, std::uint8_t hz);
std::uint8_t vl53l5cx_start_ranging(VL53L5CX_Configuration* dev);
std::uint8_t vl53l5cx_check_data_ready(VL53L5CX_Configuration* dev, std::uint8_t* ready);
std::uint8_t vl53l5cx_get_ranging_data(VL53L5CX_Configuration* dev, VL53L5CX_ResultsData* out);

}  // extern "C"
