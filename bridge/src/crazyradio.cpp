// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/bridge/crazyradio.hpp"

#include <algorithm>
#include <thread>

namespace tofpilot::bridge {

namespace {

constexpr std::chrono::milliseconds kOutTimeout{100};
constexpr std::chrono::milliseconds kInTimeout{100};
constexpr std::uint8_t kNullHeader = 0xF3;  // port 15, channel 3
// The safelink handshake: a null-port packet the nRF51 echoes, resetting both toggles.
constexpr std::array<std::uint8_t, 3> kSafelinkEnable{0xFF, 0x05, 0x01};
constexpr std::chrono::milliseconds kSafelinkRetryEvery{200};

}  // namespace

// ---- Crazyradio -----------------------------------------------------------------------------

Crazyradio::Crazyradio(std::unique_ptr<UsbDevice> device) : device_(std::move(device)) {}

bool Crazyradio::set_defaults() {
  return device_->vendor_out(kSetPower, 3, 0, {}) &&        // 0 dBm
         device_->vendor_out(kSetArc, 3, 0, {}) &&          // 3 retries
         device_->vendor_out(kSetArd, 0x80 | 32, 0, {}) &&  // ack wait sized for 32 bytes
         device_->vendor_out(kAckEnable, 1, 0, {});
}

bool Crazyradio::tune(std::uint8_t channel, DataRate rate, std::uint64_t address) {
  if (channel_ != channel) {
    if (!device_->vendor_out(kSetChannel, channel, 0, {})) return false;
    channel_ = channel;
  }
  if (rate_ != rate) {
    if (!device_->vendor_out(kSetDataRate, static_cast<std::uint16_t>(rate), 0, {})) return false;
    rate_ = rate;
  }
  if (address_ != address) {
    std::array<std::uint8_t, 5> bytes{};  // most significant byte first
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      bytes[i] = static_cast<std::uint8_t>(address >> (8 * (4 - i)));
    }
    if (!device_->vendor_out(kSetAddress, 0, 0, bytes)) return false;
    address_ = address;
  }
  return true;
}

std::optional<RadioAck> Crazyradio::exchange(std::span<const std::uint8_t> packet) {
  if (packet.empty() || packet.size() > 32) return std::nullopt;
  if (device_->bulk_out(packet, kOutTimeout) != static_cast<int>(packet.size())) {
    return std::nullopt;
  }
  std::array<std::uint8_t, 64> in{};
  const int got = device_->bulk_in(in, kInTimeout);
  if (got <= 0) return std::nullopt;
  RadioAck ack;
  ack.acked = (in[0] & 0x01) != 0;
  ack.power_detector = (in[0] & 0x02) != 0;
  ack.retries = static_cast<std::uint8_t>(in[0] >> 4);
  ack.size = static_cast<std::uint8_t>(std::min(got - 1, 32));
  std::copy_n(in.begin() + 1, ack.size, ack.payload.begin());
  return ack;
}

// ---- RadioLink ------------------------------------------------------------------------------

RadioLink::RadioLink(std::shared_ptr<Crazyradio> radio, const LinkUri& uri, Options options)
    : radio_(std::move(radio)), uri_(uri), options_(options) {
  if (uri.safelink) {
    std::lock_guard<std::mutex> lock(radio_->mutex());
    try_safelink_locked();
  }
}

LinkCounters RadioLink::counters() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return counters_;
}

std::optional<Link::Clock::time_point> RadioLink::last_heard() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return last_heard_;
}

bool RadioLink::safelink_active() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return safelink_;
}

void RadioLink::try_safelink_locked() {
  const auto now = Clock::now();
  if (last_safelink_try_ && now - *last_safelink_try_ < kSafelinkRetryEvery) return;
  last_safelink_try_ = now;
  if (!radio_->tune(uri_.channel, uri_.rate, uri_.address)) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    ++counters_.send_errors;
    return;
  }
  for (int i = 0; i < options_.safelink_attempts; ++i) {
    const auto ack = radio_->exchange(kSafelinkEnable);
    if (!ack || !ack->acked) continue;
    if (ack->size >= 3 && ack->payload[0] == kSafelinkEnable[0] &&
        ack->payload[1] == kSafelinkEnable[1] && ack->payload[2] == kSafelinkEnable[2]) {
      std::lock_guard<std::mutex> lock(state_mutex_);
      safelink_ = true;
      // After the reset the first uplink carries up = 0 and the first downlink down = 1.
      up_bit_ = false;
      down_bit_ = true;
      last_heard_ = Clock::now();
      return;
    }
  }
}

void RadioLink::take_ack_locked(const RadioAck& ack) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  last_heard_ = Clock::now();
  counters_.retransmissions += ack.retries;
  if (safelink_) up_bit_ = !up_bit_;  // the nRF51 took this uplink packet
  if (ack.size == 0) return;
  if (safelink_) {
    const bool down = (ack.payload[0] & 0x04) != 0;
    if (down != down_bit_) {  // the previous downlink packet, sent again: we have it
      ++counters_.duplicates_dropped;
      return;
    }
    down_bit_ = !down_bit_;
  }
  const protocol::CrtpDecoded d = protocol::decode_crtp({ack.payload.data(), ack.size});
  if (!d.packet) {
    ++counters_.bad_packets;
  } else if (d.packet->is_null()) {
    ++counters_.null_received;
  } else if (rx_.size() >= 256) {
    ++counters_.rx_overflows;
  } else {
    ++counters_.packets_received;
    rx_.push_back(*d.packet);
  }
}

bool RadioLink::exchange_locked(std::span<const std::uint8_t> wire_in, bool is_null) {
  if (uri_.safelink && !safelink_active()) try_safelink_locked();
  std::array<std::uint8_t, 1 + protocol::kCrtpMaxPayload> wire{};
  std::copy(wire_in.begin(), wire_in.end(), wire.begin());
  const int attempts = 1 + (safelink_active() && !is_null ? options_.resend_unacked : 0);
  for (int i = 0; i < attempts; ++i) {
    {
      std::lock_guard<std::mutex> lock(state_mutex_);
      if (safelink_) {
        wire[0] = static_cast<std::uint8_t>((wire[0] & 0xF3) | (up_bit_ ? 0x08 : 0) |
                                            (down_bit_ ? 0x04 : 0));
      }
    }
    if (!radio_->tune(uri_.channel, uri_.rate, uri_.address)) {
      std::lock_guard<std::mutex> lock(state_mutex_);
      ++counters_.send_errors;
      return false;
    }
    const auto ack = radio_->exchange({wire.data(), wire_in.size()});
    if (!ack) {
      std::lock_guard<std::mutex> lock(state_mutex_);
      ++counters_.send_errors;
      return false;
    }
    if (ack->acked) {
      take_ack_locked(*ack);
      if (!is_null) {
        std::lock_guard<std::mutex> lock(state_mutex_);
        ++counters_.packets_sent;
      }
      return true;
    }
    std::lock_guard<std::mutex> lock(state_mutex_);
    counters_.retransmissions += ack->retries;
    ++counters_.acks_lost;
  }
  return false;
}

void RadioLink::send(const protocol::CrtpPacket& packet) {
  std::array<std::uint8_t, 1 + protocol::kCrtpMaxPayload> wire{};
  protocol::CrtpPacket p = packet;
  p.link_bits = 0;
  const std::size_t n = protocol::encode_crtp(p, wire);
  std::lock_guard<std::mutex> lock(radio_->mutex());
  exchange_locked({wire.data(), n}, false);
}

std::optional<protocol::CrtpPacket> RadioLink::receive(std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  for (;;) {
    if (!rx_.empty()) {
      protocol::CrtpPacket p = rx_.front();
      rx_.pop_front();
      return p;
    }
    const auto now = Clock::now();
    if (now >= end) return std::nullopt;
    if (!uri_.autoping) {
      std::this_thread::sleep_for(std::min<Clock::duration>(end - now, options_.idle_poll));
      continue;
    }
    // Downlink rides only on acks: poll with a null packet (crtp.md §13).
    {
      const std::array<std::uint8_t, 1> null{kNullHeader};
      std::lock_guard<std::mutex> lock(radio_->mutex());
      exchange_locked(null, true);
    }
    empty_acks_ = rx_.empty() ? empty_acks_ + 1 : 0;
    if (empty_acks_ > options_.busy_polls) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(end - Clock::now(), options_.idle_poll));
    }
  }
}

// ---- RadioPool and open_link ----------------------------------------------------------------

std::unique_ptr<Link> RadioPool::open(const LinkUri& uri, RadioLink::Options options) {
  if (uri.kind != LinkUri::Kind::kRadio) throw LinkError(uri.text() + ": not a radio:// link");
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t found = bus_->count();
  if (found == 0) {
    throw LinkError(uri.text() +
                    ": no Crazyradio PA found (USB 1915:7777). Is it plugged in, and can this "
                    "user open it (udev rule, see bridge/README.md)?");
  }
  const std::size_t index = uri.dongle < 0 ? 0 : static_cast<std::size_t>(uri.dongle);
  if (index >= found || index >= radios_.size()) {
    throw LinkError(uri.text() + ": dongle " + std::to_string(index) + " asked for, but " +
                    std::to_string(found) + " Crazyradio PA(s) found (numbered from 0)");
  }
  if (!radios_[index]) {
    auto radio = std::make_shared<Crazyradio>(bus_->open(index));
    if (!radio->set_defaults()) {
      throw LinkError(uri.text() + ": the Crazyradio at " + radio->device().where() +
                      " does not take vendor requests (firmware too old, or not a Crazyradio)");
    }
    radios_[index] = std::move(radio);
  }
  return std::make_unique<RadioLink>(radios_[index], uri, options);
}

std::unique_ptr<Link> open_link(std::string_view text, RadioPool* radios) {
  const LinkUriParse parsed = parse_link_uri(text);
  if (!parsed.uri) throw LinkError(parsed.error);
  if (parsed.uri->kind == LinkUri::Kind::kUdp) return open_udp_link(*parsed.uri);
  if (radios == nullptr) throw LinkError(parsed.uri->text() + ": no radio support here");
  return radios->open(*parsed.uri);
}

}  // namespace tofpilot::bridge
