// SPDX-License-Identifier: Apache-2.0
// Bare-metal harness of tools/m4-bench: reads frames.bin from QEMU's working directory
// through semihosting, runs AvoidanceCore::step on every frame between the two marker
// functions (counted by the m4insn TCG plugin) and writes every decision to m4_out.bin.
// State is reset at the start of each record and kept across its frames, in file order.
// File formats: bench_record.hpp. Exit status: 0 = success, see ExitCode otherwise.
#include <array>
#include <cstddef>
#include <cstdint>

#include "bench_record.hpp"
#include "semihost.h"

#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/onboard/tofpilot_policy.hpp"

namespace m4 = tofpilot::onboard::m4bench;
using tofpilot::onboard::AvoidanceCore;
using tofpilot::onboard::DepthFrame;
using tofpilot::onboard::FrameDecision;
using tofpilot::onboard::MotionEstimate;
using tofpilot::onboard::TofpilotDecision;
using tofpilot::onboard::TofpilotPolicy;

// The measured region is everything between the return of m4_mark_begin and the return of
// m4_mark_end. noipa keeps GCC from dropping or inlining the empty calls.
extern "C" __attribute__((noipa, used)) void m4_mark_begin(void) {
  __asm volatile("" ::: "memory");
}
extern "C" __attribute__((noipa, used)) void m4_mark_end(void) { __asm volatile("" ::: "memory"); }

namespace {

enum ExitCode : int {
  kOk = 0,
  kOpenInput = 10,
  kOpenOutput = 11,
  kBadHeader = 12,
  kShortRead = 13,
  kShortWrite = 14,
  kBadRecord = 15,
  kCountMismatch = 16,
};

constexpr char kInputName[] = "frames.bin";
constexpr char kOutputName[] = "m4_out.bin";
constexpr std::uint32_t kMaxFramesPerRecord = 1u << 24;  // sanity bound
constexpr std::size_t kChunkFrames = 32;                 // frames per semihosting read

// Semihosting I/O buffers (static: the stack stays small, no heap exists).
std::array<std::uint8_t, kChunkFrames * m4::kFrameBytes> g_in;
std::array<std::uint8_t, kChunkFrames * m4::kDecisionBytes> g_out;
// The policies (static: their fixed memory is part of the image, as on the drone).
AvoidanceCore g_core;
TofpilotPolicy g_tofpilot;

bool read_exact(int fd, void* buf, std::size_t len) { return sh_read(fd, buf, len) == 0; }
bool write_exact(int fd, const void* buf, std::size_t len) { return sh_write(fd, buf, len) == 0; }

// "<label><n>" appended to `p`; returns the new end. No printf: newlib's pulls in malloc.
char* append(char* p, const char* label, std::uint32_t n) {
  while (*label != '\0') *p++ = *label++;
  char digits[10];
  int k = 0;
  do {
    digits[k++] = static_cast<char>('0' + n % 10);
    n /= 10;
  } while (n != 0);
  while (k > 0) *p++ = digits[--k];
  return p;
}

int run() {
  const int in = sh_open(kInputName, SH_MODE_RB);
  if (in < 0) return kOpenInput;
  const int out = sh_open(kOutputName, SH_MODE_WB);
  if (out < 0) return kOpenOutput;

  std::array<std::uint8_t, m4::kFileHeaderBytes> header{};
  if (!read_exact(in, header.data(), header.size())) return kShortRead;
  if (m4::get_u32(&header[0]) != m4::kFramesMagic ||
      m4::get_u32(&header[4]) != m4::kFormatVersion) {
    return kBadHeader;
  }
  const std::uint32_t records = m4::get_u32(&header[8]);
  const std::uint32_t total_frames = m4::get_u32(&header[12]);
  m4::put_file_header(header.data(), m4::kDecisionsMagic,
                      static_cast<std::uint32_t>(m4::kDecisionWords), records);
  if (!write_exact(out, header.data(), header.size())) return kShortWrite;

  DepthFrame frame{};
  MotionEstimate motion{};
  FrameDecision decision{};
  TofpilotDecision tofpilot{};
  std::uint32_t frames_done = 0;
  for (std::uint32_t r = 0; r < records; ++r) {
    std::array<std::uint8_t, m4::kFrameRecordHeaderBytes> rh{};
    if (!read_exact(in, rh.data(), rh.size())) return kShortRead;
    const std::uint32_t count = m4::get_u32(&rh[0]);
    const std::uint32_t width = m4::get_u32(&rh[4]);
    const std::uint32_t policy = m4::get_u32(&rh[8]);
    if (count > kMaxFramesPerRecord || (width != 4 && width != 8)) return kBadRecord;
    if (policy != m4::kPolicyPaper && policy != m4::kPolicyTofpilot) return kBadRecord;
    m4::put_u32(rh.data(), count);
    if (!write_exact(out, rh.data(), m4::kDecisionRecordHeaderBytes)) return kShortWrite;

    g_core.reset();  // the state right after take-off
    g_tofpilot.reset();
    for (std::uint32_t done = 0; done < count;) {
      const std::uint32_t rest = count - done;
      const std::size_t n = rest < kChunkFrames ? rest : kChunkFrames;
      if (!read_exact(in, g_in.data(), n * m4::kFrameBytes)) return kShortRead;
      for (std::size_t k = 0; k < n; ++k) {
        m4::decode_frame(&g_in[k * m4::kFrameBytes], width, &frame);
        m4::decode_motion(&g_in[k * m4::kFrameBytes], &motion);
        if (policy == m4::kPolicyTofpilot) {
          m4_mark_begin();
          g_tofpilot.decide(frame, motion, &tofpilot);
          m4_mark_end();
          m4::encode_tofpilot_decision(tofpilot, &g_out[k * m4::kDecisionBytes]);
        } else {
          m4_mark_begin();
          g_core.step(frame, &decision);
          m4_mark_end();
          m4::encode_decision(decision, &g_out[k * m4::kDecisionBytes]);
        }
      }
      if (!write_exact(out, g_out.data(), n * m4::kDecisionBytes)) return kShortWrite;
      done += static_cast<std::uint32_t>(n);
    }
    frames_done += count;
  }
  if (sh_close(out) != 0) return kShortWrite;
  (void)sh_close(in);
  if (frames_done != total_frames) return kCountMismatch;

  char line[96];
  char* p = append(line, "m4-bench guest: records=", records);
  p = append(p, " frames=", frames_done);
  *p++ = '\n';
  *p = '\0';
  sh_write0(line);
  return kOk;
}

}  // namespace

int main() { return run(); }
