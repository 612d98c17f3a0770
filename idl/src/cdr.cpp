// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/idl/cdr.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include "tofpilot/idl/idl_texts.hpp"  // generated: kIdlText_<snake> from idl/tofpilot/msg/*.idl

namespace tofpilot::idl::cdr {
namespace {

template <typename T>
T byte_swapped(T v) noexcept {
  std::array<std::uint8_t, sizeof(T)> b{};
  std::memcpy(b.data(), &v, sizeof(T));
  std::reverse(b.begin(), b.end());
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

// Writes XCDR1 little-endian: every primitive aligned to its size (at most 8) from the start
// of the body, which follows the encapsulation header.
class Out {
 public:
  explicit Out(std::vector<std::uint8_t>* buffer) : b_(buffer) {
    b_->assign({0x00, 0x01, 0x00, 0x00});  // CDR_LE, no options
  }
  template <typename T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    static_assert(std::endian::native == std::endian::little, "little-endian hosts only");
    while ((b_->size() - kEncapsulationBytes) % sizeof(T) != 0) b_->push_back(0);
    const std::size_t at = b_->size();
    b_->resize(at + sizeof(T));
    std::memcpy(b_->data() + at, &v, sizeof(T));
  }
  void put(bool v) { put(static_cast<std::uint8_t>(v ? 1 : 0)); }

 private:
  std::vector<std::uint8_t>* b_;
};

class In {
 public:
  In(std::span<const std::uint8_t> payload, Representation r) : p_(payload) {
    swap_ = r == Representation::kCdrBe || r == Representation::kCdr2Be;
    // XCDR2 aligns 8-byte primitives to 4.
    max_align_ = (r == Representation::kCdr2Be || r == Representation::kCdr2Le) ? 4 : 8;
  }
  template <typename T>
  bool get(T* v, const char* field) {
    static_assert(std::is_arithmetic_v<T>);
    const std::size_t align = std::min(sizeof(T), max_align_);
    std::size_t at = pos_;
    while ((at - kEncapsulationBytes) % align != 0) ++at;
    if (at + sizeof(T) > p_.size()) {
      error_ = {p_.size(), "payload ends inside field '" + std::string(field) + "' (" +
                               std::to_string(sizeof(T)) + " bytes at offset " +
                               std::to_string(at) + ", payload has " + std::to_string(p_.size()) +
                               ")"};
      return false;
    }
    std::memcpy(v, p_.data() + at, sizeof(T));
    if (swap_) *v = byte_swapped(*v);
    pos_ = at + sizeof(T);
    return true;
  }
  bool get(bool* v, const char* field) {
    std::uint8_t b = 0;
    const std::size_t at = pos_;
    if (!get(&b, field)) return false;
    if (b > 1) {
      error_ = {at, "boolean field '" + std::string(field) + "' holds " + std::to_string(b) +
                        " (must be 0 or 1)"};
      return false;
    }
    *v = b == 1;
    return true;
  }
  // Up to 3 bytes of padding may follow the last field (XCDR2 marks them in the options).
  Outcome<DecodeError> finish() const {
    if (p_.size() - pos_ > 3) {
      return DecodeError{pos_, std::to_string(p_.size() - pos_) +
                                   " unexpected bytes after the last field (payload of " +
                                   std::to_string(p_.size()) + " bytes)"};
    }
    return {};
  }
  [[nodiscard]] const DecodeError& error() const { return error_; }

 private:
  std::span<const std::uint8_t> p_;
  std::size_t pos_ = kEncapsulationBytes;
  bool swap_ = false;
  std::size_t max_align_ = 8;
  DecodeError error_;
};

}  // namespace

Outcome<DecodeError> check_header(std::span<const std::uint8_t> payload,
                                  Representation* representation) {
  if (payload.size() < kEncapsulationBytes) {
    return DecodeError{0, "payload of " + std::to_string(payload.size()) +
                              " bytes is shorter than the 4-byte encapsulation header"};
  }
  const auto id = static_cast<std::uint16_t>((payload[0] << 8) | payload[1]);
  switch (static_cast<Representation>(id)) {
    case Representation::kCdrBe:
    case Representation::kCdrLe:
    case Representation::kCdr2Be:
    case Representation::kCdr2Le: *representation = static_cast<Representation>(id); return {};
  }
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%04x", id);
  return DecodeError{0, std::string("unsupported encapsulation ") + hex +
                            " (CDR_BE/CDR_LE 0x0000/0x0001 and CDR2_BE/CDR2_LE 0x0006/0x0007 "
                            "are read; tofpilot types are @final)"};
}

std::optional<std::uint16_t> peek_drone_id(std::span<const std::uint8_t> payload) noexcept {
  Representation r{};
  if (payload.size() < kEncapsulationBytes + 2 || !check_header(payload, &r).ok()) {
    return std::nullopt;
  }
  const bool big = r == Representation::kCdrBe || r == Representation::kCdr2Be;
  return static_cast<std::uint16_t>(big ? (payload[4] << 8) | payload[5]
                                        : (payload[5] << 8) | payload[4]);
}

#define TOFPILOT_CDR_ENC_FIELD(type, name) out.put(static_cast<type>(msg.name));
#define TOFPILOT_CDR_ENC_ENUM(type, name) out.put(static_cast<std::uint8_t>(msg.name));
#define TOFPILOT_CDR_ENC_ARRAY(type, name, size) \
  for (const type v : msg.name) out.put(v);
#define TOFPILOT_CDR_DEC_FIELD(type, name) \
  if (!in.get(&msg->name, #name)) return in.error();
#define TOFPILOT_CDR_DEC_ENUM(type, name)      \
  {                                            \
    std::uint8_t v = 0;                        \
    if (!in.get(&v, #name)) return in.error(); \
    msg->name = static_cast<type>(v);          \
  }
#define TOFPILOT_CDR_DEC_ARRAY(type, name, size) \
  for (type & v : msg->name)                     \
    if (!in.get(&v, #name)) return in.error();
#define TOFPILOT_CDR_DEFINE(Name, snake, FIELDS)                                  \
  void encode(const Name& msg, std::vector<std::uint8_t>* payload) {              \
    Out out(payload);                                                             \
    FIELDS(TOFPILOT_CDR_ENC_FIELD, TOFPILOT_CDR_ENC_ENUM, TOFPILOT_CDR_ENC_ARRAY) \
  }                                                                               \
  Outcome<DecodeError> decode(std::span<const std::uint8_t> payload, Name* msg) { \
    Representation r{};                                                           \
    if (auto h = check_header(payload, &r); !h.ok()) return h;                    \
    In in(payload, r);                                                            \
    FIELDS(TOFPILOT_CDR_DEC_FIELD, TOFPILOT_CDR_DEC_ENUM, TOFPILOT_CDR_DEC_ARRAY) \
    return in.finish();                                                           \
  }
TOFPILOT_MESSAGES(TOFPILOT_CDR_DEFINE)

namespace {

template <typename Msg>
std::optional<std::uint32_t> own_seq(const Msg& m) {
  if constexpr (requires { m.seq; }) {
    return m.seq;
  } else {
    return std::nullopt;  // a decision's frame_seq is its frame's, not the writer's own count
  }
}

}  // namespace

std::optional<std::uint32_t> peek_sequence(MessageKind kind,
                                           std::span<const std::uint8_t> payload) {
  switch (kind) {
#define TOFPILOT_CDR_SEQ(Name, snake, FIELDS)           \
  case MessageKind::k##Name: {                          \
    Name m{};                                           \
    if (!decode(payload, &m).ok()) return std::nullopt; \
    return own_seq(m);                                  \
  }
    TOFPILOT_MESSAGES(TOFPILOT_CDR_SEQ)
#undef TOFPILOT_CDR_SEQ
  }
  return std::nullopt;
}

Outcome<DecodeError> check(MessageKind kind, std::span<const std::uint8_t> payload) {
  switch (kind) {
#define TOFPILOT_CDR_CHECK(Name, snake, FIELDS) \
  case MessageKind::k##Name: {                  \
    Name m{};                                   \
    return decode(payload, &m);                 \
  }
    TOFPILOT_MESSAGES(TOFPILOT_CDR_CHECK)
#undef TOFPILOT_CDR_CHECK
  }
  return DecodeError{0, "unknown message kind"};
}

std::string_view idl_text(MessageKind kind) noexcept {
  switch (kind) {
#define TOFPILOT_CDR_IDL(Name, snake, FIELDS) \
  case MessageKind::k##Name: return kIdlText_##snake;
    TOFPILOT_MESSAGES(TOFPILOT_CDR_IDL)
#undef TOFPILOT_CDR_IDL
  }
  return {};
}

std::size_t max_encoded_size(MessageKind kind) noexcept {
  switch (kind) {
#define TOFPILOT_CDR_SIZE(Name, snake, FIELDS) \
  case MessageKind::k##Name: return encoded(Name{}).size();
    TOFPILOT_MESSAGES(TOFPILOT_CDR_SIZE)
#undef TOFPILOT_CDR_SIZE
  }
  return 0;
}

}  // namespace tofpilot::idl::cdr
