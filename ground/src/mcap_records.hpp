// SPDX-License-Identifier: Apache-2.0
// Private: MCAP opcodes and little-endian field encoding shared by the writer and the reader.
#pragma once

#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

namespace tofpilot::ground::mcap::detail {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
inline constexpr std::size_t kRecordPrefix = 9;  // opcode u8 + length u64

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

[[nodiscard]] std::string_view op_name(std::uint8_t op) noexcept;

/// Appends little-endian fields.
class Put {
 public:
  explicit Put(std::vector<std::uint8_t>* out) : b_(out) {}
  template <typename T>
  Put& le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      b_->push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
    }
    return *this;
  }
  Put& u8(std::uint8_t v) { return le(v); }
  Put& u16(std::uint16_t v) { return le(v); }
  Put& u32(std::uint32_t v) { return le(v); }
  Put& u64(std::uint64_t v) { return le(v); }
  Put& str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b_->insert(b_->end(), s.begin(), s.end());
    return *this;
  }
  Put& raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b_->insert(b_->end(), c, c + n);
    return *this;
  }

 private:
  std::vector<std::uint8_t>* b_;
};

}  // namespace tofpilot::ground::mcap::detail
