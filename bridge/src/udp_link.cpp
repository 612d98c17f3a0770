// SPDX-License-Identifier: Apache-2.0
// The UDP link: one datagram = one raw CRTP packet (crtp.md §14), no framing, no safelink.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "tofpilot/bridge/link.hpp"

namespace tofpilot::bridge {

namespace {

class UdpLink final : public Link {
 public:
  explicit UdpLink(const LinkUri& uri) : uri_(uri) {
    if (uri.kind != LinkUri::Kind::kUdp) throw LinkError(uri.text() + ": not a udp:// link");
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw LinkError(uri.text() + ": socket: " + std::strerror(errno));
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(uri.port);
    if (::inet_pton(AF_INET, uri.host.c_str(), &to.sin_addr) != 1) {
      ::close(fd_);
      throw LinkError(uri.text() + ": '" + uri.host + "' is not an IPv4 address");
    }
    // Connected: only that peer's datagrams arrive, and a closed port shows as ECONNREFUSED.
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) {
      const int e = errno;
      ::close(fd_);
      throw LinkError(uri.text() + ": connect: " + std::strerror(e));
    }
  }
  ~UdpLink() override { ::close(fd_); }
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  void send(const protocol::CrtpPacket& packet) override {
    std::array<std::uint8_t, 1 + protocol::kCrtpMaxPayload> wire{};
    const std::size_t n = protocol::encode_crtp(packet, wire);
    if (::send(fd_, wire.data(), n, MSG_NOSIGNAL) != static_cast<ssize_t>(n)) {
      ++counters_.send_errors;  // e.g. ECONNREFUSED: nobody listens there (yet)
      return;
    }
    ++counters_.packets_sent;
  }

  std::optional<protocol::CrtpPacket> receive(std::chrono::milliseconds timeout) override {
    const auto end = Clock::now() + timeout;
    for (;;) {
      std::array<std::uint8_t, 64> buf{};
      const ssize_t got = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_TRUNC);
      if (got >= 0) {
        last_heard_ = Clock::now();
        const auto size = static_cast<std::size_t>(got);
        // MSG_TRUNC reports the datagram's real length: an oversized one is not cut to fit.
        const protocol::CrtpDecoded d =
            protocol::decode_crtp({buf.data(), std::min(size, buf.size())});
        if (size > buf.size() || !d.packet) {
          ++counters_.bad_packets;
        } else if (d.packet->is_null()) {
          ++counters_.null_received;
        } else {
          ++counters_.packets_received;
          return d.packet;
        }
        continue;
      }
      if (errno == ECONNREFUSED) ++counters_.send_errors;  // an earlier datagram bounced
      const auto now = Clock::now();
      if (now >= end) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - now);
      ::poll(&p, 1, static_cast<int>(std::max<std::chrono::milliseconds::rep>(1, left.count())));
    }
  }

  [[nodiscard]] LinkCounters counters() const override { return counters_; }
  [[nodiscard]] const LinkUri& uri() const override { return uri_; }
  [[nodiscard]] std::optional<Clock::time_point> last_heard() const override { return last_heard_; }

 private:
  LinkUri uri_;
  int fd_ = -1;
  LinkCounters counters_;
  std::optional<Clock::time_point> last_heard_;
};

}  // namespace

std::unique_ptr<Link> open_udp_link(const LinkUri& uri) { return std::make_unique<UdpLink>(uri); }

}  // namespace tofpilot::bridge
