// SPDX-License-Identifier: Apache-2.0
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <lz4frame.h>

#include "mcap_records.hpp"

#include "tofpilot/ground/mcap.hpp"

namespace tofpilot::ground::mcap {

using detail::Op;

namespace detail {
std::string_view op_name(std::uint8_t op) noexcept {
  switch (op) {
    case kHeader: return "Header";
    case kFooter: return "Footer";
    case kSchema: return "Schema";
    case kChannel: return "Channel";
    case kMessage: return "Message";
    case kChunk: return "Chunk";
    case kMessageIndex: return "Message Index";
    case kChunkIndex: return "Chunk Index";
    case kAttachment: return "Attachment";
    case kAttachmentIndex: return "Attachment Index";
    case kStatistics: return "Statistics";
    case kMetadata: return "Metadata";
    case kMetadataIndex: return "Metadata Index";
    case kSummaryOffset: return "Summary Offset";
    case kDataEnd: return "Data End";
    default: return op >= 0x80 ? "private" : "unknown";
  }
}
}  // namespace detail

namespace {

constexpr std::uint64_t kMaxChunkBytes = 128ULL << 20;  // ours are 1 MiB; a bound for bad input

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

// Reads the fields of one record; the first failure is kept with its offset.
class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> content, std::uint64_t file_offset, std::uint8_t op)
      : c_(content), offset_(file_offset), op_(op) {}
  template <typename T>
  bool le(T* v, const char* field) {
    if (!need(sizeof(T), field)) return false;
    std::uint64_t x = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) x |= std::uint64_t{c_[pos_ + i]} << (8 * i);
    *v = static_cast<T>(x);
    pos_ += sizeof(T);
    return true;
  }
  bool str(std::string* s, const char* field) {
    std::uint32_t n = 0;
    if (!le(&n, field) || !need(n, field)) return false;
    s->assign(reinterpret_cast<const char*>(c_.data() + pos_), n);
    pos_ += n;
    return true;
  }
  template <typename Len>
  bool bytes(std::span<const std::uint8_t>* out, const char* field) {
    Len n = 0;
    if (!le(&n, field) || !need(n, field)) return false;
    *out = c_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  bool map(Metadata* m, const char* field) {
    std::span<const std::uint8_t> body;
    if (!bytes<std::uint32_t>(&body, field)) return false;
    Cursor inner(body, offset_, op_);
    while (inner.pos_ < body.size()) {
      std::string k;
      std::string v;
      if (!inner.str(&k, field) || !inner.str(&v, field)) {
        error_ = inner.error_;
        return false;
      }
      (*m)[k] = v;
    }
    return true;
  }
  std::span<const std::uint8_t> rest() {
    auto r = c_.subspan(pos_);
    pos_ = c_.size();
    return r;
  }
  [[nodiscard]] const Problem& error() const { return error_; }

 private:
  bool need(std::uint64_t n, const char* field) {
    if (n <= c_.size() - pos_) return true;
    error_ = {offset_, std::string(detail::op_name(op_)) + " record: field '" + field + "' needs " +
                           std::to_string(n) + " bytes at +" +
                           std::to_string(detail::kRecordPrefix + pos_) + ", the record has " +
                           std::to_string(c_.size() - pos_) + " left"};
    return false;
  }
  std::span<const std::uint8_t> c_;
  std::size_t pos_ = 0;
  std::uint64_t offset_;
  std::uint8_t op_;
  Problem error_;
};

}  // namespace

class Parser {
 public:
  explicit Parser(File* f) : f_(*f), b_(f->bytes_) {}

  void run() {
    f_.size_bytes = b_.size();
    if (b_.size() < 8 || std::memcmp(b_.data(), detail::kMagic, 8) != 0) {
      problem(0,
              "not an MCAP file: the first 8 bytes are not the MCAP magic "
              "(89 4D 43 41 50 30 0D 0A)");
      return;
    }
    std::size_t pos = 8;
    bool first = true;
    bool footer = false;
    bool truncated = false;
    while (pos < b_.size()) {
      if (b_.size() - pos < detail::kRecordPrefix) {
        problem(pos, "file ends inside a record header (" + std::to_string(b_.size() - pos) +
                         " bytes left): truncated");
        truncated = true;
        break;
      }
      const std::uint8_t op = b_[pos];
      std::uint64_t len = 0;
      for (std::size_t i = 0; i < 8; ++i) len |= std::uint64_t{b_[pos + 1 + i]} << (8 * i);
      if (len > b_.size() - pos - detail::kRecordPrefix) {
        problem(pos, "truncated: " + std::string(detail::op_name(op)) + " record declares " +
                         std::to_string(len) + " bytes, the file ends " +
                         std::to_string(b_.size() - pos - detail::kRecordPrefix) +
                         " bytes after its header");
        truncated = true;
        break;
      }
      const auto content = std::span(b_).subspan(pos + detail::kRecordPrefix, len);
      if (first && op != Op::kHeader) problem(pos, "the first record is not a Header");
      first = false;
      if (op == Op::kFooter) {
        footer_record(pos, content);
        footer = true;
        break;
      }
      record(op, pos, content, /*in_chunk=*/false, 0);
      if (op == Op::kDataEnd) data_end(pos, content);
      pos += detail::kRecordPrefix + len;
    }
    if (!footer && !truncated) {
      problem(b_.size(), "no footer: the file was not closed (recording interrupted?)");
    }
    check_references();
  }

 private:
  void problem(std::uint64_t offset, std::string what) {
    f_.problems.push_back({offset, std::move(what)});
  }

  void record(std::uint8_t op, std::uint64_t offset, std::span<const std::uint8_t> c, bool in_chunk,
              std::uint64_t chunk_offset) {
    Cursor r(c, offset, op);
    const std::uint64_t at = in_chunk ? chunk_offset : offset;
    switch (op) {
      case Op::kHeader:
        if (!r.str(&f_.profile, "profile") || !r.str(&f_.library, "library")) bad(r);
        return;
      case Op::kSchema: {
        Schema s;
        std::span<const std::uint8_t> data;
        if (!r.le(&s.id, "id") || !r.str(&s.name, "name") || !r.str(&s.encoding, "encoding") ||
            !r.bytes<std::uint32_t>(&data, "data")) {
          return bad(r, at);
        }
        if (s.id == 0) return problem(at, "Schema record with id 0 (reserved for no schema)");
        s.data.assign(data.begin(), data.end());
        f_.schemas[s.id] = std::move(s);
        return;
      }
      case Op::kChannel: {
        Channel ch;
        if (!r.le(&ch.id, "id") || !r.le(&ch.schema_id, "schema_id") ||
            !r.str(&ch.topic, "topic") || !r.str(&ch.message_encoding, "message_encoding") ||
            !r.map(&ch.metadata, "metadata")) {
          return bad(r, at);
        }
        f_.channels[ch.id] = std::move(ch);
        return;
      }
      case Op::kMessage: {
        Message m;
        if (!r.le(&m.channel_id, "channel_id") || !r.le(&m.sequence, "sequence") ||
            !r.le(&m.log_time_ns, "log_time") || !r.le(&m.publish_time_ns, "publish_time")) {
          return bad(r, at);
        }
        m.data = r.rest();
        m.record_offset = at;
        f_.messages.push_back(m);
        return;
      }
      case Op::kChunk:
        if (in_chunk) return problem(at, "a Chunk inside a Chunk");
        return chunk(offset, r);
      case Op::kStatistics: {
        std::uint64_t n = 0;
        if (!r.le(&n, "message_count")) return bad(r, at);
        f_.summary_message_count = n;
        return;
      }
      case Op::kMetadata: {
        std::string name;
        Metadata m;
        if (!r.str(&name, "name") || !r.map(&m, "metadata")) return bad(r, at);
        f_.metadata[name] = std::move(m);
        return;
      }
      default:
        if (in_chunk && op != Op::kMessage) {
          return problem(at, std::string("a ") + std::string(detail::op_name(op)) +
                                 " record inside a chunk (only Schema, Channel, Message belong)");
        }
        return;  // indexes, attachments, private and unknown records: not needed to read
    }
  }

  void bad(const Cursor& r, std::optional<std::uint64_t> at = std::nullopt) {
    Problem p = r.error();
    if (at) p.offset = *at;
    f_.problems.push_back(std::move(p));
  }

  void chunk(std::uint64_t offset, Cursor& r) {
    ++f_.chunks;
    std::uint64_t start = 0;
    std::uint64_t end = 0;
    std::uint64_t size = 0;
    std::uint32_t crc = 0;
    std::string compression;
    std::span<const std::uint8_t> records;
    const std::string where = "chunk at offset " + std::to_string(offset);
    if (!r.le(&start, "message_start_time") || !r.le(&end, "message_end_time") ||
        !r.le(&size, "uncompressed_size") || !r.le(&crc, "uncompressed_crc") ||
        !r.str(&compression, "compression") || !r.bytes<std::uint64_t>(&records, "records")) {
      ++f_.chunks_lost;
      return bad(r);
    }
    ++f_.chunk_compressions[compression];
    if (size > kMaxChunkBytes) {
      ++f_.chunks_lost;
      return problem(offset, where + ": declares " + std::to_string(size) +
                                 " uncompressed bytes (limit " + std::to_string(kMaxChunkBytes) +
                                 "): skipped");
    }
    std::vector<std::uint8_t> out;
    std::string error;
    if (compression.empty()) {
      if (records.size() != size) {
        error = "holds " + std::to_string(records.size()) + " bytes but declares " +
                std::to_string(size);
      } else {
        out.assign(records.begin(), records.end());
      }
    } else if (compression == "zstd") {
      // The frame says its own size: a chunk that disagrees is refused before allocating.
      const unsigned long long framed = ZSTD_getFrameContentSize(records.data(), records.size());
      if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != size) {
        ++f_.chunks_lost;
        return problem(
            offset, where + ": the zstd frame holds " +
                        (framed == ZSTD_CONTENTSIZE_ERROR ? std::string("no valid header")
                                                          : std::to_string(framed) + " bytes") +
                        ", the chunk declares " + std::to_string(size) + ": its messages are lost");
      }
      out.resize(static_cast<std::size_t>(size));
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), records.data(), records.size());
      if (ZSTD_isError(n) != 0U) {
        error = std::string("zstd: ") + ZSTD_getErrorName(n);
      } else if (n != size) {
        error =
            "zstd gave " + std::to_string(n) + " bytes, the chunk declares " + std::to_string(size);
      }
    } else if (compression == "lz4") {
      error = lz4(records, size, &out);
    } else {
      error = "unknown compression '" + compression + "'";
    }
    if (error.empty() && crc != 0) {
      const std::uint32_t computed = crc32(out);
      if (computed != crc) {
        error = "CRC mismatch (stored " + hex32(crc) + ", computed " + hex32(computed) + ")";
      }
    }
    if (!error.empty()) {
      ++f_.chunks_lost;
      return problem(offset, where + ": " + error + ": its messages are lost");
    }
    f_.chunk_buffers_.push_back(std::move(out));
    const std::vector<std::uint8_t>& buf = f_.chunk_buffers_.back();
    std::size_t pos = 0;
    while (pos < buf.size()) {
      if (buf.size() - pos < detail::kRecordPrefix) {
        ++f_.chunks_lost;
        return problem(offset, where + ": a record header at +" + std::to_string(pos) +
                                   " runs past the chunk's end: the rest is lost");
      }
      const std::uint8_t op = buf[pos];
      std::uint64_t len = 0;
      for (std::size_t i = 0; i < 8; ++i) len |= std::uint64_t{buf[pos + 1 + i]} << (8 * i);
      if (len > buf.size() - pos - detail::kRecordPrefix) {
        ++f_.chunks_lost;
        return problem(offset, where + ": " + std::string(detail::op_name(op)) + " record at +" +
                                   std::to_string(pos) + " declares " + std::to_string(len) +
                                   " bytes, past the chunk's end: the rest is lost");
      }
      record(op, offset, std::span(buf).subspan(pos + detail::kRecordPrefix, len), true, offset);
      pos += detail::kRecordPrefix + len;
    }
  }

  static std::string lz4(std::span<const std::uint8_t> in, std::uint64_t size,
                         std::vector<std::uint8_t>* out) {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)) != 0U) {
      return "lz4: no decompression context";
    }
    out->resize(static_cast<std::size_t>(size));
    std::size_t in_at = 0;
    std::size_t out_at = 0;
    std::string error;
    for (;;) {
      std::size_t dst = out->size() - out_at;
      std::size_t src = in.size() - in_at;
      const std::size_t hint =
          LZ4F_decompress(ctx, out->data() + out_at, &dst, in.data() + in_at, &src, nullptr);
      if (LZ4F_isError(hint) != 0U) {
        error = std::string("lz4: ") + LZ4F_getErrorName(hint);
        break;
      }
      in_at += src;
      out_at += dst;
      if (hint == 0) break;  // frame complete
      if (src == 0 && dst == 0) {
        error = "lz4: the frame is incomplete or larger than the chunk declares";
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (error.empty() && out_at != size) {
      error = "lz4 gave " + std::to_string(out_at) + " bytes, the chunk declares " +
              std::to_string(size);
    }
    return error;
  }

  void data_end(std::uint64_t offset, std::span<const std::uint8_t> c) {
    Cursor r(c, offset, Op::kDataEnd);
    std::uint32_t crc = 0;
    if (!r.le(&crc, "data_section_crc")) return bad(r);
    if (crc == 0) return;
    const std::uint32_t computed = crc32(std::span(b_).first(static_cast<std::size_t>(offset)));
    if (computed != crc) {
      problem(offset, "data section CRC mismatch (stored " + hex32(crc) + ", computed " +
                          hex32(computed) + "): a byte before offset " + std::to_string(offset) +
                          " is damaged");
    }
  }

  void footer_record(std::uint64_t offset, std::span<const std::uint8_t> c) {
    Cursor r(c, offset, Op::kFooter);
    std::uint64_t summary_start = 0;
    std::uint64_t summary_offset_start = 0;
    std::uint32_t crc = 0;
    if (!r.le(&summary_start, "summary_start") ||
        !r.le(&summary_offset_start, "summary_offset_start") || !r.le(&crc, "summary_crc")) {
      return bad(r);
    }
    const std::uint64_t end = offset + detail::kRecordPrefix + c.size();
    if (b_.size() - end != 8 || std::memcmp(b_.data() + end, detail::kMagic, 8) != 0) {
      problem(end, "the footer is not followed by the closing magic at the end of the file");
    }
    if (summary_start == 0) return;  // no summary
    if (summary_start > offset) {
      return problem(offset, "footer: summary_start " + std::to_string(summary_start) +
                                 " lies after the footer");
    }
    if (crc != 0) {
      const std::uint32_t computed = crc32(std::span(b_).subspan(
          static_cast<std::size_t>(summary_start),
          static_cast<std::size_t>(offset + detail::kRecordPrefix + 16 - summary_start)));
      if (computed != crc) {
        return problem(summary_start, "summary CRC mismatch (stored " + hex32(crc) + ", computed " +
                                          hex32(computed) + ")");
      }
    }
    f_.has_summary = true;
  }

  void check_references() {
    for (const auto& [id, ch] : f_.channels) {
      if (ch.schema_id != 0 && f_.schemas.count(ch.schema_id) == 0) {
        problem(0, "channel " + std::to_string(id) + " '" + ch.topic + "' refers to schema " +
                       std::to_string(ch.schema_id) + ", which the file does not define");
      }
    }
    std::map<std::uint16_t, std::pair<std::uint64_t, std::uint64_t>> orphans;  // count, offset
    std::erase_if(f_.messages, [&](const Message& m) {
      if (f_.channels.count(m.channel_id) != 0) return false;
      auto& o = orphans[m.channel_id];
      if (o.first++ == 0) o.second = m.record_offset;
      return true;
    });
    for (const auto& [id, o] : orphans) {
      problem(o.second, std::to_string(o.first) + " messages on channel " + std::to_string(id) +
                            ", which the file does not define: dropped");
    }
  }

  File& f_;
  const std::vector<std::uint8_t>& b_;
};

File File::parse(std::vector<std::uint8_t> bytes) {
  File f;
  f.bytes_ = std::move(bytes);
  Parser(&f).run();
  return f;
}

File File::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError("cannot open " + path.string() + ": " + std::strerror(errno));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw McapError("cannot read " + path.string() + ": " + std::strerror(errno));
  return parse(std::move(bytes));
}

std::uint64_t File::messages_lost() const noexcept {
  if (!summary_message_count || *summary_message_count <= messages.size()) return 0;
  return *summary_message_count - messages.size();
}

std::vector<const Message*> File::by_log_time() const {
  std::vector<const Message*> out;
  out.reserve(messages.size());
  for (const Message& m : messages) out.push_back(&m);
  std::stable_sort(out.begin(), out.end(), [](const Message* a, const Message* b) {
    return a->log_time_ns < b->log_time_ns;
  });
  return out;
}

const Schema* File::schema_of(const Channel& channel) const {
  const auto it = schemas.find(channel.schema_id);
  return it == schemas.end() ? nullptr : &it->second;
}

}  // namespace tofpilot::ground::mcap
