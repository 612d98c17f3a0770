/* SPDX-License-Identifier: Apache-2.0 */
/* Startup for the bare-metal bench (STM32F405 / QEMU netduinoplus2): the 16 system vectors,
 * .data copy, .bss clear, FPU enable, C++ constructors, main(), semihosting exit. No
 * interrupts are enabled, so no IRQ vectors are needed. */
#include <stdint.h>

#include "semihost.h"

extern uint32_t _estack;
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);

int main(void);
void Reset_Handler(void);
void Default_Handler(void);

#define M4_EXIT_FAULT 0x7f /* any exception or fault ends the run with this status */

void Default_Handler(void) { sh_exit(M4_EXIT_FAULT); }

__attribute__((noreturn)) void Reset_Handler(void) {
  const uint32_t* src = &_sidata;
  uint32_t* dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  /* CPACR: full access to CP10/CP11 (the FPU) before any float instruction runs. */
  *(volatile uint32_t*)0xE000ED88u |= (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();
  sh_exit(main());
}

typedef void (*vector_t)(void);

__attribute__((section(".isr_vector"), used)) const vector_t m4_vector_table[16] = {
    (vector_t)(uintptr_t)&_estack, /* initial stack pointer */
    Reset_Handler,
    Default_Handler, /* NMI */
    Default_Handler, /* HardFault */
    Default_Handler, /* MemManage */
    Default_Handler, /* BusFault */
    Default_Handler, /* UsageFault */
    0,
    0,
    0,
    0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMonitor */
    0,
    Default_Handler, /* PendSV */
    Default_Handler, /* SysTick */
};
