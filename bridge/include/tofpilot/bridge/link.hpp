// SPDX-License-Identifier: Apache-2.0
// Links to a Crazyflie behind one interface, chosen by URI (crtp.md §12-14):
//   radio://<dongle>/<channel>/<250K|1M|2M>/<address>[?safelink=0&autoping=0]  Crazyradio PA
//   udp://<host>:<port>                                 SITL or `tofpilot sim serve --crtp-udp`
// A link moves whole CRTP packets; it drops null packets and counts everything it drops.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tofpilot/host/error.hpp"
#include "tofpilot/protocol/crtp.hpp"

namespace tofpilot::bridge {

/// A link that cannot be opened (bad URI, no radio, socket error); the message names the URI.
class LinkError : public Error {
 public:
  using Error::Error;
};

enum class DataRate : std::uint8_t { k250K = 0, k1M = 1, k2M = 2 };
[[nodiscard]] std::string_view to_string(DataRate r) noexcept;

struct LinkUri {
  enum class Kind : std::uint8_t { kRadio, kUdp };
  Kind kind = Kind::kUdp;
  // radio://
  int dongle = 0;             ///< index among the Crazyradios found; -1 = "*" (any)
  std::uint8_t channel = 80;  ///< 0-125: 2400 + channel MHz
  DataRate rate = DataRate::k2M;
  std::uint64_t address = 0xE7E7E7E7E7;  ///< 40 bits
  bool safelink = true;                  ///< no duplicates uplink, no loss downlink
  bool autoping = true;                  ///< poll with null packets when idle
  // udp://
  std::string host;  ///< a dotted IPv4 address or "localhost"
  std::uint16_t port = 0;

  /// The canonical form (what status messages and LinkStatus show).
  [[nodiscard]] std::string text() const;
  /// Two links on one dongle, channel and rate share the radio (time-multiplexed by address).
  [[nodiscard]] bool same_radio(const LinkUri& o) const noexcept {
    return kind == Kind::kRadio && o.kind == Kind::kRadio && dongle == o.dongle;
  }
};

/// A parsed URI or what is wrong with it ("radio://0/200/2M/E7: channel 200 is not 0-125").
struct LinkUriParse {
  std::optional<LinkUri> uri;
  std::string error;
};
[[nodiscard]] LinkUriParse parse_link_uri(std::string_view text);

struct LinkCounters {
  std::uint64_t packets_sent = 0;
  std::uint64_t packets_received = 0;    ///< decoded and passed up (null packets excluded)
  std::uint64_t null_received = 0;       ///< idle acks and keep-alives, dropped
  std::uint64_t bad_packets = 0;         ///< undecodable: empty or longer than 31 bytes, dropped
  std::uint64_t acks_lost = 0;           ///< radio: not acknowledged after the dongle's retries
  std::uint64_t retransmissions = 0;     ///< radio: the dongle's retries, summed
  std::uint64_t duplicates_dropped = 0;  ///< safelink: a downlink packet seen twice
  std::uint64_t send_errors = 0;         ///< socket or USB transfer errors
  std::uint64_t rx_overflows = 0;        ///< received packets dropped on a full queue
};

class Link {
 public:
  using Clock = std::chrono::steady_clock;
  virtual ~Link() = default;
  /// Sends one packet. Never throws: failures are counted (the drone may just be away).
  virtual void send(const protocol::CrtpPacket& packet) = 0;
  /// The next packet from the drone within `timeout` (a radio link polls meanwhile).
  virtual std::optional<protocol::CrtpPacket> receive(std::chrono::milliseconds timeout) = 0;
  [[nodiscard]] virtual LinkCounters counters() const = 0;
  [[nodiscard]] virtual const LinkUri& uri() const = 0;
  /// When the drone was last heard (any ack or packet); nullopt if never.
  [[nodiscard]] virtual std::optional<Clock::time_point> last_heard() const = 0;
};

/// A UDP link: one datagram per CRTP packet to and from host:port (crtp.md §14).
/// @throws LinkError if the URI is not udp:// or the socket cannot be set up.
[[nodiscard]] std::unique_ptr<Link> open_udp_link(const LinkUri& uri);

}  // namespace tofpilot::bridge
