// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for what a drone sends: arbitrary bytes, cut into packets by a length byte
// each, through the CRTP decoder and the ToF reassembler. Checks the promises: no read past any
// input (ASan), a delivered frame is always well formed, counters only grow.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "tofpilot/protocol/crtp.hpp"
#include "tofpilot/protocol/tof_framing.hpp"

using namespace tofpilot::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  TofReassembler reassembler;
  std::uint64_t seen = 0;
  std::size_t at = 0;
  while (at < size) {
    const std::size_t len = data[at++] % 40;  // 0..39: also empty and oversized packets
    const std::size_t n = len < size - at ? len : size - at;
    const CrtpDecoded d = decode_crtp(std::span<const std::uint8_t>(data + at, n));
    at += n;
    if (!d.packet) continue;
    if (d.packet->size > kCrtpMaxPayload) std::abort();
    (void)parse_protocol_version(*d.packet);
    (void)read_le<float>(d.packet->data(), d.packet->size > 2 ? d.packet->size - 2u : 0u);
    const auto frame = reassembler.push(*d.packet);
    const auto& c = reassembler.counters();
    const std::uint64_t total =
        c.frames + c.frames_lost + c.chunks_bad + c.chunks_duplicate + c.chunks_stale;
    if (total < seen) std::abort();  // counters never go down
    seen = total;
    if (!frame) continue;
    if (frame->resolution != 4 && frame->resolution != 8) std::abort();
    if (frame->sensor > 1) std::abort();
    const std::size_t zones = std::size_t{frame->resolution} * frame->resolution;
    for (std::size_t z = 0; z < 64; ++z) {
      if (frame->nb_target[z] > 1) std::abort();
      if (z >= zones &&
          (frame->distance_mm[z] != 0 || frame->status[z] != 0 || frame->nb_target[z] != 0)) {
        std::abort();  // nothing beyond the frame's zones
      }
    }
  }
  return 0;
}
