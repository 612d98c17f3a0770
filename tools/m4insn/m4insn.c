/* SPDX-License-Identifier: Apache-2.0 */
/* m4insn: QEMU TCG plugin counting the guest instructions between two marker addresses.
 *
 * Written for Debian 12's QEMU 7.2 (plugin API version 1). QEMU ships no qemu-plugin.h
 * there, so the few API functions used are declared below.
 *
 * Arguments:  begin=<addr>  end=<addr>  [out=<file>]
 *   Every execution of the instruction at `begin` starts a region, the next execution of
 *   the instruction at `end` closes it; the region's count covers the instructions after the
 *   first `begin` instruction up to and including the `end` instruction. The Thumb bit of
 *   the addresses is ignored. Instructions are counted per translation block (exact as long
 *   as no exception leaves a block part-way inside a region).
 *   At exit the plugin prints one line to stderr:
 *     m4insn: calls=<n> total=<insns> mean=<x> min=<n> p50=<n> p99=<n> max=<n> unmatched=<n>
 *   (percentiles by nearest rank) and, with out=, writes every region's count to <file>,
 *   one decimal per line, in execution order.
 *
 * Build: gcc -O2 -shared -fPIC -o libm4insn.so m4insn.c */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
typedef void (*m4insn_exec_cb_t)(unsigned int vcpu_index, void* userdata);

/* QEMU 7.2, include/qemu/qemu-plugin.h (API v1): the subset used here. */
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
                                           void (*cb)(qemu_plugin_id_t, struct qemu_plugin_tb*));
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb* tb, int op /* 0: ADD_U64 */,
                                              void* ptr, uint64_t imm);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn* insn, m4insn_exec_cb_t cb,
                                            int flags /* 0: QEMU_PLUGIN_CB_NO_REGS */,
                                            void* userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, void (*cb)(qemu_plugin_id_t, void*),
                                    void* userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb* tb);
struct qemu_plugin_insn* qemu_plugin_tb_get_insn(const struct qemu_plugin_tb* tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn* insn);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

static uint64_t g_insns; /* instructions executed so far (per-TB inline add) */
static uint64_t g_begin_addr = ~0ull;
static uint64_t g_end_addr = ~0ull;
static uint64_t g_start;     /* g_insns at the last `begin` */
static int g_open;           /* inside a region */
static uint64_t g_unmatched; /* `end` without `begin`, or `begin` twice */
static uint64_t* g_deltas;   /* every region's count */
static size_t g_count, g_capacity;
static int g_oom;
static char* g_out_path; /* copied: QEMU may free argv after install */

static void on_begin(unsigned int vcpu, void* udata) {
  (void)vcpu;
  (void)udata;
  if (g_open) ++g_unmatched;
  g_open = 1;
  g_start = g_insns;
}

static void on_end(unsigned int vcpu, void* udata) {
  (void)vcpu;
  (void)udata;
  if (!g_open) {
    ++g_unmatched;
    return;
  }
  g_open = 0;
  if (g_count == g_capacity) {
    size_t cap = g_capacity ? 2 * g_capacity : 65536;
    uint64_t* p = realloc(g_deltas, cap * sizeof *p);
    if (!p) {
      g_oom = 1;
      return;
    }
    g_deltas = p;
    g_capacity = cap;
  }
  g_deltas[g_count++] = g_insns - g_start;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  size_t n = qemu_plugin_tb_n_insns(tb);
  qemu_plugin_register_vcpu_tb_exec_inline(tb, 0, &g_insns, n);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    uint64_t a = qemu_plugin_insn_vaddr(insn);
    if (a == g_begin_addr) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, 0, NULL);
    if (a == g_end_addr) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, 0, NULL);
  }
}

static int cmp_u64(const void* a, const void* b) {
  uint64_t x = *(const uint64_t*)a, y = *(const uint64_t*)b;
  return (x > y) - (x < y);
}

/* Nearest rank: the smallest value with at least p % of the values at or below it. */
static uint64_t percentile(const uint64_t* sorted, size_t n, unsigned p) {
  if (n == 0) return 0;
  size_t rank = (n * p + 99) / 100;
  if (rank == 0) rank = 1;
  return sorted[rank - 1];
}

static void on_exit_cb(qemu_plugin_id_t id, void* udata) {
  (void)id;
  (void)udata;
  if (g_out_path) {
    FILE* f = fopen(g_out_path, "w");
    if (!f) {
      fprintf(stderr, "m4insn: error: cannot write %s\n", g_out_path);
    } else {
      for (size_t i = 0; i < g_count; ++i) fprintf(f, "%llu\n", (unsigned long long)g_deltas[i]);
      if (fclose(f) != 0) fprintf(stderr, "m4insn: error: cannot write %s\n", g_out_path);
    }
  }
  uint64_t sum = 0;
  for (size_t i = 0; i < g_count; ++i) sum += g_deltas[i];
  if (g_count) qsort(g_deltas, g_count, sizeof *g_deltas, cmp_u64);
  if (g_oom) fprintf(stderr, "m4insn: error: out of memory, counts incomplete\n");
  fprintf(stderr,
          "m4insn: calls=%zu total=%llu mean=%.2f min=%llu p50=%llu p99=%llu max=%llu "
          "unmatched=%llu\n",
          g_count, (unsigned long long)g_insns, g_count ? (double)sum / (double)g_count : 0.0,
          (unsigned long long)(g_count ? g_deltas[0] : 0),
          (unsigned long long)percentile(g_deltas, g_count, 50),
          (unsigned long long)percentile(g_deltas, g_count, 99),
          (unsigned long long)(g_count ? g_deltas[g_count - 1] : 0),
          (unsigned long long)(g_unmatched + (uint64_t)g_open + (uint64_t)g_oom));
  free(g_deltas);
  free(g_out_path);
  g_deltas = NULL;
  g_out_path = NULL;
  g_count = g_capacity = 0;
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id,
                                                               const void* info, int argc,
                                                               char** argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    if (!strncmp(argv[i], "begin=", 6)) {
      g_begin_addr = strtoull(argv[i] + 6, NULL, 0) & ~1ull;
    } else if (!strncmp(argv[i], "end=", 4)) {
      g_end_addr = strtoull(argv[i] + 4, NULL, 0) & ~1ull;
    } else if (!strncmp(argv[i], "out=", 4)) {
      free(g_out_path);
      g_out_path = strdup(argv[i] + 4);
    } else {
      fprintf(stderr, "m4insn: unknown argument '%s' (begin=, end=, out=)\n", argv[i]);
      return -1;
    }
  }
  if (g_begin_addr == ~0ull || g_end_addr == ~0ull) {
    fprintf(stderr, "m4insn: begin=<addr> and end=<addr> are required\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_exit_cb, NULL);
  return 0;
}
