/* SPDX-License-Identifier: Apache-2.0 */
/* Minimal ARM semihosting (bkpt 0xab) for the bare-metal bench: console text, host files,
 * exit with a status. Under QEMU use -semihosting-config enable=on,target=native; file names
 * are resolved against QEMU's working directory. */
#ifndef TOFPILOT_M4_SEMIHOST_H
#define TOFPILOT_M4_SEMIHOST_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Open modes of SYS_OPEN (the fopen strings they stand for). */
enum { SH_MODE_RB = 1, SH_MODE_WB = 5 };

/* Prints a NUL-terminated string on the host console (SYS_WRITE0). */
void sh_write0(const char* text);
/* SYS_OPEN: returns a handle >= 0, or -1. */
int sh_open(const char* name, int mode);
/* SYS_READ / SYS_WRITE: return the number of bytes NOT transferred (0 = all of them). */
size_t sh_read(int handle, void* buf, size_t len);
size_t sh_write(int handle, const void* buf, size_t len);
/* SYS_CLOSE: 0 on success. */
int sh_close(int handle);
/* SYS_EXIT_EXTENDED (ADP_Stopped_ApplicationExit): QEMU exits with status `code`. */
__attribute__((noreturn)) void sh_exit(int code);

#ifdef __cplusplus
}
#endif

#endif
