// SPDX-License-Identifier: Apache-2.0
#include <charconv>
#include <cstdio>
#include <vector>

#include "tofpilot/bridge/link.hpp"

namespace tofpilot::bridge {

std::string_view to_string(DataRate r) noexcept {
  switch (r) {
    case DataRate::k250K: return "250K";
    case DataRate::k1M: return "1M";
    case DataRate::k2M: return "2M";
  }
  return "?";
}

std::string LinkUri::text() const {
  if (kind == Kind::kUdp) return "udp://" + host + ":" + std::to_string(port);
  char addr[16];
  std::snprintf(addr, sizeof addr, "%010llX", static_cast<unsigned long long>(address));
  std::string s = "radio://" + (dongle < 0 ? std::string("*") : std::to_string(dongle)) + "/" +
                  std::to_string(channel) + "/" + std::string(to_string(rate)) + "/" + addr;
  std::string query;
  if (!safelink) query += "safelink=0";
  if (!autoping) query += std::string(query.empty() ? "" : "&") + "autoping=0";
  return query.empty() ? s : s + "?" + query;
}

namespace {

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = s.find(sep, start);
    out.push_back(
        s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) return out;
    start = at + 1;
  }
}

template <typename T>
bool parse_number(std::string_view s, T* out, int base = 10) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out, base);
  return ec == std::errc() && end == s.data() + s.size();
}

LinkUriParse fail(std::string_view text, const std::string& why) {
  return {std::nullopt, "link URI '" + std::string(text) + "': " + why};
}

bool valid_ipv4(std::string_view host) {
  const auto parts = split(host, '.');
  if (parts.size() != 4) return false;
  for (std::string_view p : parts) {
    unsigned v = 0;
    if (!parse_number(p, &v) || v > 255) return false;
  }
  return true;
}

LinkUriParse parse_udp(std::string_view text, std::string_view rest) {
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos) return fail(text, "expected udp://<host>:<port>");
  LinkUri u;
  u.kind = LinkUri::Kind::kUdp;
  u.host = std::string(rest.substr(0, colon));
  if (u.host != "localhost" && !valid_ipv4(u.host)) {
    return fail(text, "host '" + u.host + "' is not a dotted IPv4 address or 'localhost'");
  }
  if (u.host == "localhost") u.host = "127.0.0.1";
  unsigned port = 0;
  if (!parse_number(rest.substr(colon + 1), &port) || port == 0 || port > 65535) {
    return fail(text, "port '" + std::string(rest.substr(colon + 1)) + "' is not 1-65535");
  }
  u.port = static_cast<std::uint16_t>(port);
  return {u, {}};
}

LinkUriParse parse_radio(std::string_view text, std::string_view rest) {
  std::string_view query;
  if (const std::size_t q = rest.find('?'); q != std::string_view::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  const auto parts = split(rest, '/');
  if (parts.size() < 1 || parts.size() > 4 || parts[0].empty()) {
    return fail(text, "expected radio://<dongle>/<channel>/<250K|1M|2M>/<address>");
  }
  LinkUri u;
  u.kind = LinkUri::Kind::kRadio;
  if (parts[0] == "*") {
    u.dongle = -1;
  } else if (!parse_number(parts[0], &u.dongle) || u.dongle < 0) {
    return fail(text, "dongle '" + std::string(parts[0]) + "' is not a number or '*'");
  }
  if (parts.size() > 1) {
    unsigned ch = 0;
    if (!parse_number(parts[1], &ch) || ch > 125) {
      return fail(text, "channel '" + std::string(parts[1]) + "' is not 0-125");
    }
    u.channel = static_cast<std::uint8_t>(ch);
  }
  if (parts.size() > 2) {
    if (parts[2] == "250K") {
      u.rate = DataRate::k250K;
    } else if (parts[2] == "1M") {
      u.rate = DataRate::k1M;
    } else if (parts[2] == "2M") {
      u.rate = DataRate::k2M;
    } else {
      return fail(text, "data rate '" + std::string(parts[2]) + "' is not 250K, 1M or 2M");
    }
  }
  if (parts.size() > 3) {
    // Short addresses are zero-padded to 10 hex digits (cflib's convention).
    std::uint64_t a = 0;
    if (parts[3].size() > 10 || !parse_number(parts[3], &a, 16)) {
      return fail(text, "address '" + std::string(parts[3]) + "' is not up to 10 hex digits");
    }
    u.address = a;
  }
  if (!query.empty()) {
    for (std::string_view kv : split(query, '&')) {
      const std::size_t eq = kv.find('=');
      const std::string_view key = kv.substr(0, eq);
      const std::string_view value = eq == std::string_view::npos ? "" : kv.substr(eq + 1);
      if (value != "0" && value != "1") {
        return fail(text,
                    "option '" + std::string(kv) + "': expected " + std::string(key) + "=0 or =1");
      }
      if (key == "safelink") {
        u.safelink = value == "1";
      } else if (key == "autoping") {
        u.autoping = value == "1";
      } else {
        return fail(text, "unknown option '" + std::string(key) + "' (known: safelink, autoping)");
      }
    }
  }
  return {u, {}};
}

}  // namespace

LinkUriParse parse_link_uri(std::string_view text) {
  constexpr std::string_view kRadio = "radio://";
  constexpr std::string_view kUdp = "udp://";
  if (text.substr(0, kRadio.size()) == kRadio) return parse_radio(text, text.substr(kRadio.size()));
  if (text.substr(0, kUdp.size()) == kUdp) return parse_udp(text, text.substr(kUdp.size()));
  return fail(text,
              "unknown scheme (use radio://<dongle>/<channel>/<rate>/<address> or "
              "udp://<host>:<port>)");
}

}  // namespace tofpilot::bridge
