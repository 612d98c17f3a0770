// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for MCAP files (recordings people hand us): arbitrary bytes through the
// reader, then every message it keeps through the CDR codec of its channel's type. The reader
// must never crash or read out of bounds, must keep its promises (a kept message lies inside
// the file's buffers and has a defined channel; lost counts add up), and every payload the
// codec accepts must re-encode to bytes that decode and re-encode identically.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "tofpilot/ground/mcap.hpp"
#include "tofpilot/ground/recording.hpp"
#include "tofpilot/idl/cdr.hpp"

namespace {

using namespace tofpilot;

// A payload the codec accepts re-encodes to bytes that decode and re-encode identically.
template <typename Msg>
void round_trip(std::span<const std::uint8_t> payload) {
  Msg m{};
  if (!idl::cdr::decode(payload, &m).ok()) return;
  const std::vector<std::uint8_t> once = idl::cdr::encoded(m);
  Msg again{};
  if (!idl::cdr::decode(once, &again).ok()) std::abort();
  if (idl::cdr::encoded(again) != once) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const ground::mcap::File f =
      ground::mcap::File::parse(std::vector<std::uint8_t>(data, data + size));
  if (f.size_bytes != size) std::abort();
  if (f.chunks_lost > f.chunks) std::abort();
  if (f.summary_message_count && f.messages_lost() + f.messages.size() < *f.summary_message_count)
    std::abort();
  for (const ground::mcap::Message& m : f.messages) {
    const auto ch = f.channels.find(m.channel_id);
    if (ch == f.channels.end()) std::abort();  // the reader drops messages of unknown channels
    volatile std::uint8_t sink = 0;
    for (const std::uint8_t b : m.data)
      sink = static_cast<std::uint8_t>(sink ^ b);  // in bounds (ASan)
    const auto kind = ground::kind_of_channel(f, ch->second);
    if (!kind) continue;
    switch (*kind) {
#define TOFPILOT_FUZZ_KIND(Name, snake, FIELDS) \
  case idl::MessageKind::k##Name: round_trip<idl::Name>(m.data); break;
      TOFPILOT_MESSAGES(TOFPILOT_FUZZ_KIND)
#undef TOFPILOT_FUZZ_KIND
    }
  }
  (void)f.by_log_time();
  return 0;
}
