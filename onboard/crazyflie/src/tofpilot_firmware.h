// SPDX-License-Identifier: Apache-2.0
// The crazyflie-firmware and VL53L5CX driver API the app uses. Inside a firmware checkout
// (the out-of-tree app build) these are the firmware's and ST's own headers; for the compile
// check in this repository (TOFPILOT_COMPILE_CHECK) they are check/firmware_api.h, our own
// declarations of the documented API. No firmware or ST source is in this repository.
#pragma once

#ifdef TOFPILOT_COMPILE_CHECK
#include "firmware_api.h"
#else
extern "C" {
#include "FreeRTOS.h"
#include "app.h"
#include "app_channel.h"
#include "commander.h"
#include "log.h"
#include "param.h"
#include "stabilizer_types.h"
#include "task.h"
#include "vl53l5cx_api.h"
}
#endif
