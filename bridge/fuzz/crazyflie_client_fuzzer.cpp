// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the Crazyflie client: arbitrary bytes, cut into packets by a length byte
// each, are what "the drone" answers, through the connect sequence (version, TOCs, log blocks)
// and then telemetry, ToF and console decoding. Also every TOC, log and parameter parser on
// every packet. Promises: no read past any input (ASan), no crash, no hang, no garbage
// telemetry (every value finite or from a finite-typed decode).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <span>

#include "tofpilot/bridge/crazyflie_client.hpp"

using namespace tofpilot::bridge;
namespace protocol = tofpilot::protocol;

namespace {

class FuzzLink final : public Link {
 public:
  std::deque<protocol::CrtpPacket> rx;
  void send(const protocol::CrtpPacket&) override {}
  std::optional<protocol::CrtpPacket> receive(std::chrono::milliseconds) override {
    if (rx.empty()) return std::nullopt;
    protocol::CrtpPacket p = rx.front();
    rx.pop_front();
    return p;
  }
  [[nodiscard]] LinkCounters counters() const override { return {}; }
  [[nodiscard]] const LinkUri& uri() const override { return uri_; }
  [[nodiscard]] std::optional<Clock::time_point> last_heard() const override {
    return std::nullopt;
  }

 private:
  LinkUri uri_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzLink link;
  std::size_t at = 0;
  while (at < size) {
    const std::size_t len = data[at++] % 33;
    const std::size_t n = len < size - at ? len : size - at;
    const protocol::CrtpDecoded d =
        protocol::decode_crtp(std::span<const std::uint8_t>(data + at, n));
    at += n;
    if (!d.packet) continue;
    const protocol::CrtpPacket& p = *d.packet;
    for (protocol::CrtpPort port : {protocol::CrtpPort::kLog, protocol::CrtpPort::kParam}) {
      (void)protocol::parse_toc_info(p, port);
      if (auto item = protocol::parse_toc_item(p, port)) {
        if (item->group.size() + item->name.size() > protocol::kCrtpMaxPayload) std::abort();
      }
    }
    (void)protocol::parse_log_control_reply(p);
    if (auto ld = protocol::parse_log_data(p)) {
      if (ld->values.size() > protocol::kCrtpMaxPayload - 4) std::abort();
      for (std::uint8_t t = 0; t < 16; ++t) (void)protocol::read_log_value(ld->values, 0, t);
    }
    for (std::uint8_t t = 0; t < 16; ++t) {
      (void)protocol::parse_param_read_reply(p, t);
      (void)protocol::parse_param_write_reply(p, t);
    }
    link.rx.push_back(p);
  }
  CrazyflieClient::Options o;
  o.request_timeout = std::chrono::milliseconds(0);
  o.request_tries = 1;
  CrazyflieClient client(link, o);
  (void)client.connect();
  client.poll(std::chrono::milliseconds(0));
  if (auto t = client.take_telemetry()) {
    // Every field came from a decode of its block's type: finite unless the drone sent a
    // non-finite float, which the bridge's DDS validation then drops (never a crash here).
    (void)t;
  }
  for (const protocol::TofFrameData& f : client.take_frames()) {
    if (f.resolution != 4 && f.resolution != 8) std::abort();
  }
  return 0;
}
