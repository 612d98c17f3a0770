// SPDX-License-Identifier: Apache-2.0
// CDR (de)serialization of the tofpilot messages without any DDS library: what a recording
// stores, what import-dataset writes and what record/replay tools decode. A payload is an RTPS
// SerializedPayload: the 4-byte encapsulation header (representation id big-endian, options)
// followed by the body. encode() writes what both vendors put on the wire for our @final types
// (CDR_LE = XCDR1 little-endian); decode() reads XCDR1 and XCDR2 (PLAIN_CDR2), either byte order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tofpilot/host/outcome.hpp"
#include "tofpilot/idl/messages.hpp"
#include "tofpilot/idl/topics.hpp"

namespace tofpilot::idl::cdr {

inline constexpr std::size_t kEncapsulationBytes = 4;

/// Representation identifiers (the first two header bytes, big-endian).
enum class Representation : std::uint16_t {
  kCdrBe = 0x0000,   ///< XCDR1 big-endian
  kCdrLe = 0x0001,   ///< XCDR1 little-endian (what encode() writes)
  kCdr2Be = 0x0006,  ///< XCDR2 plain, big-endian
  kCdr2Le = 0x0007,  ///< XCDR2 plain, little-endian
};

/// Why a payload could not be decoded, and where (byte offset from the start of the payload,
/// header included).
struct DecodeError {
  std::size_t offset = 0;
  std::string what;
};

#define TOFPILOT_CDR_DECLARE(Name, snake, FIELDS)                   \
  void encode(const Name& msg, std::vector<std::uint8_t>* payload); \
  [[nodiscard]] Outcome<DecodeError> decode(std::span<const std::uint8_t> payload, Name* msg);
TOFPILOT_MESSAGES(TOFPILOT_CDR_DECLARE)
#undef TOFPILOT_CDR_DECLARE

/// encode() into a new buffer.
template <typename Msg>
[[nodiscard]] std::vector<std::uint8_t> encoded(const Msg& msg) {
  std::vector<std::uint8_t> out;
  encode(msg, &out);
  return out;
}

/// Checks the header: ok with the representation, or the error.
[[nodiscard]] Outcome<DecodeError> check_header(std::span<const std::uint8_t> payload,
                                                Representation* representation);

/// The key (drone_id, the first field of every message) of an encoded payload, without
/// decoding the rest; nullopt if the payload is too short or has an unknown header.
[[nodiscard]] std::optional<std::uint16_t> peek_drone_id(
    std::span<const std::uint8_t> payload) noexcept;

/// The writer's own sequence number of a payload of that kind (`seq`; nullopt for a decision,
/// whose frame_seq is its frame's, and for a payload that does not decode). Gaps in it, per writer
/// and drone, are samples lost on the way (the recorder counts them).
[[nodiscard]] std::optional<std::uint32_t> peek_sequence(MessageKind kind,
                                                         std::span<const std::uint8_t> payload);

/// Decodes a payload of the given kind to check that it is well-formed.
[[nodiscard]] Outcome<DecodeError> check(MessageKind kind, std::span<const std::uint8_t> payload);

/// The message's IDL file, verbatim (self-contained: no includes, no preprocessor), as an
/// MCAP `omgidl` schema carries it.
[[nodiscard]] std::string_view idl_text(MessageKind kind) noexcept;

/// Largest encoded payload of a kind, header included.
[[nodiscard]] std::size_t max_encoded_size(MessageKind kind) noexcept;

}  // namespace tofpilot::idl::cdr
