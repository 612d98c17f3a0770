/* SPDX-License-Identifier: Apache-2.0 */
/* STM32F405 (Crazyflie 2.1 MCU; QEMU netduinoplus2): memory regions, given before m4.ld. */
MEMORY {
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
