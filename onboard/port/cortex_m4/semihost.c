/* SPDX-License-Identifier: Apache-2.0 */
#include "semihost.h"

#include <stdint.h>

enum {
  SYS_OPEN = 0x01,
  SYS_CLOSE = 0x02,
  SYS_WRITE0 = 0x04,
  SYS_WRITE = 0x05,
  SYS_READ = 0x06,
  SYS_EXIT_EXTENDED = 0x20
};
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

static inline uintptr_t sh_call(uintptr_t op, const void* arg) {
  register uintptr_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void sh_write0(const char* text) { (void)sh_call(SYS_WRITE0, text); }

int sh_open(const char* name, int mode) {
  size_t len = 0;
  while (name[len] != '\0') ++len;
  const uintptr_t block[3] = {(uintptr_t)name, (uintptr_t)mode, (uintptr_t)len};
  return (int)sh_call(SYS_OPEN, block);
}

size_t sh_read(int handle, void* buf, size_t len) {
  const uintptr_t block[3] = {(uintptr_t)handle, (uintptr_t)buf, (uintptr_t)len};
  return (size_t)sh_call(SYS_READ, block);
}

size_t sh_write(int handle, const void* buf, size_t len) {
  const uintptr_t block[3] = {(uintptr_t)handle, (uintptr_t)buf, (uintptr_t)len};
  return (size_t)sh_call(SYS_WRITE, block);
}

int sh_close(int handle) {
  const uintptr_t block[1] = {(uintptr_t)handle};
  return (int)sh_call(SYS_CLOSE, block);
}

void sh_exit(int code) {
  const uintptr_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, (uintptr_t)code};
  for (;;) (void)sh_call(SYS_EXIT_EXTENDED, block);
}
