// SPDX-License-Identifier: Apache-2.0
#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

#include <lz4frame.h>

#include "mcap_records.hpp"

#include "tofpilot/ground/mcap.hpp"

namespace tofpilot::ground::mcap {

using detail::Op;
using detail::Put;

std::string_view to_string(Compression c) noexcept {
  switch (c) {
    case Compression::kLz4: return "lz4";
    case Compression::kZstd: return "zstd";
    case Compression::kNone: break;
  }
  return "";
}

std::optional<Compression> parse_compression(std::string_view s) noexcept {
  if (s.empty() || s == "none") return Compression::kNone;
  if (s == "lz4") return Compression::kLz4;
  if (s == "zstd") return Compression::kZstd;
  return std::nullopt;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  // zlib's crc32 is the IEEE CRC-32 MCAP specifies; it takes at most 4 GiB per call.
  uLong c = crc;
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1U << 30);
    c = ::crc32(c, bytes.data() + at, static_cast<uInt>(n));
    at += n;
  }
  return static_cast<std::uint32_t>(c);
}

namespace {

void put_map(Put& p, const Metadata& m) {
  std::vector<std::uint8_t> body;
  Put b(&body);
  for (const auto& [k, v] : m) b.str(k).str(v);
  p.u32(static_cast<std::uint32_t>(body.size())).raw(body.data(), body.size());
}

// A Schema or Channel record's content: in the data section when added, again in the summary.
std::vector<std::uint8_t> encode(const Schema& s) {
  std::vector<std::uint8_t> c;
  Put(&c)
      .u16(s.id)
      .str(s.name)
      .str(s.encoding)
      .u32(static_cast<std::uint32_t>(s.data.size()))
      .raw(s.data.data(), s.data.size());
  return c;
}

std::vector<std::uint8_t> encode(const Channel& ch) {
  std::vector<std::uint8_t> c;
  Put p(&c);
  p.u16(ch.id).u16(ch.schema_id).str(ch.topic).str(ch.message_encoding);
  put_map(p, ch.metadata);
  return c;
}

std::vector<std::uint8_t> compress(Compression c, int zstd_level,
                                   const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out;
  switch (c) {
    case Compression::kNone: return in;
    case Compression::kZstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), zstd_level);
      if (ZSTD_isError(n) != 0U) throw McapError(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case Compression::kLz4: {
      // MCAP's lz4 is the LZ4 frame format.
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n =
          LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n) != 0U) throw McapError(std::string("lz4: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return out;
    }
  }
  return in;
}

}  // namespace

struct Writer::ChunkIndex {
  std::uint64_t start_ns = 0;
  std::uint64_t end_ns = 0;
  std::uint64_t chunk_offset = 0;
  std::uint64_t chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

Writer::Writer(const std::filesystem::path& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw McapError("cannot create " + path.string() + ": " + std::strerror(errno));
  }
  write_bytes(detail::kMagic);
  data_crc_ = crc32(detail::kMagic);
  std::vector<std::uint8_t> header;
  Put(&header).str(options_.profile).str(options_.library);
  put_record(Op::kHeader, header);
  std::fflush(file_);
}

Writer::~Writer() {
  if (closed_ || file_ == nullptr) return;
  try {
    close();
  } catch (const std::exception& e) {
    std::cerr << "mcap: " << e.what() << "\n";
  }
  if (file_ != nullptr) std::fclose(file_);
}

void Writer::write_bytes(std::span<const std::uint8_t> bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw McapError("cannot write " + path_.string() + ": " + std::strerror(errno));
  }
  stats_.bytes_written += bytes.size();
}

void Writer::put_record(std::uint8_t opcode, const std::vector<std::uint8_t>& content) {
  put_record(opcode, content, &data_crc_);
}

void Writer::put_record(std::uint8_t opcode, const std::vector<std::uint8_t>& content,
                        std::uint32_t* crc) {
  std::uint8_t prefix[detail::kRecordPrefix];
  prefix[0] = opcode;
  const std::uint64_t n = content.size();
  for (int i = 0; i < 8; ++i) prefix[1 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  *crc = crc32(prefix, *crc);
  *crc = crc32(content, *crc);
  write_bytes(prefix);
  write_bytes(content);
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::span<const std::uint8_t> data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name),
           std::string(encoding), std::vector<std::uint8_t>(data.begin(), data.end())};
  put_record(Op::kSchema, encode(s));
  std::fflush(file_);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding, const Metadata& metadata) {
  Channel ch{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, std::string(topic),
             std::string(message_encoding), metadata};
  put_record(Op::kChannel, encode(ch));
  std::fflush(file_);
  channels_.push_back(std::move(ch));
  return channels_.back().id;
}

void Writer::add_metadata(std::string_view name, const Metadata& metadata) {
  std::vector<std::uint8_t> c;
  Put p(&c);
  p.str(name);
  put_map(p, metadata);
  const std::uint64_t offset = stats_.bytes_written;
  put_record(Op::kMetadata, c);
  std::fflush(file_);
  metadata_indexes_.push_back({offset, detail::kRecordPrefix + c.size(), std::string(name)});
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  if (chunk_records_.empty()) {
    chunk_start_ns_ = log_time_ns;
    chunk_end_ns_ = log_time_ns;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_records_.size());
  Put p(&chunk_records_);
  p.u8(Op::kMessage).u64(2 + 4 + 8 + 8 + data.size());
  p.u16(channel_id)
      .u32(sequence)
      .u64(log_time_ns)
      .u64(publish_time_ns)
      .raw(data.data(), data.size());
  ++stats_.messages;
  ++channel_counts_[channel_id];
  message_start_ns_ = std::min(message_start_ns_, log_time_ns);
  message_end_ns_ = std::max(message_end_ns_, log_time_ns);
  if (chunk_records_.size() >= options_.chunk_size_bytes) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_records_.empty()) {
    std::fflush(file_);
    return;
  }
  const std::vector<std::uint8_t> compressed =
      compress(options_.compression, options_.zstd_level, chunk_records_);
  std::vector<std::uint8_t> c;
  c.reserve(compressed.size() + 64);
  Put p(&c);
  p.u64(chunk_start_ns_).u64(chunk_end_ns_).u64(chunk_records_.size());
  p.u32(crc32(chunk_records_)).str(to_string(options_.compression));
  p.u64(compressed.size()).raw(compressed.data(), compressed.size());

  auto index = std::make_unique<ChunkIndex>();
  index->start_ns = chunk_start_ns_;
  index->end_ns = chunk_end_ns_;
  index->chunk_offset = stats_.bytes_written;
  index->chunk_length = detail::kRecordPrefix + c.size();
  index->compressed_size = compressed.size();
  index->uncompressed_size = chunk_records_.size();
  put_record(Op::kChunk, c);
  const std::uint64_t indexes_start = stats_.bytes_written;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<std::uint8_t> m;
    Put q(&m);
    q.u16(channel).u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, offset] : entries) q.u64(t).u64(offset);
    index->message_index_offsets[channel] = stats_.bytes_written;
    put_record(Op::kMessageIndex, m);
  }
  index->message_index_length = stats_.bytes_written - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  stats_.uncompressed_bytes += chunk_records_.size();
  ++stats_.chunks;
  chunk_records_.clear();
  chunk_index_.clear();
  if (std::fflush(file_) != 0) {
    throw McapError("cannot write " + path_.string() + ": " + std::strerror(errno));
  }
}

void Writer::close() {
  if (closed_) return;
  flush_chunk();
  std::vector<std::uint8_t> c;
  // Data End carries the CRC of everything before it (magic and header included).
  Put(&c).u32(data_crc_);
  put_record(Op::kDataEnd, c);

  // Summary: groups by opcode, each pointed at by a Summary Offset record.
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  const std::uint64_t summary_start = stats_.bytes_written;
  std::uint32_t summary_crc = 0;
  auto summary_record = [&](std::uint8_t op, const std::vector<std::uint8_t>& content) {
    put_record(op, content, &summary_crc);
  };
  auto group = [&](std::uint8_t op, auto&& emit) {
    const std::uint64_t start = stats_.bytes_written;
    emit();
    if (stats_.bytes_written > start) groups.push_back({op, start, stats_.bytes_written - start});
  };
  group(Op::kSchema, [&] {
    for (const Schema& s : schemas_) summary_record(Op::kSchema, encode(s));
  });
  group(Op::kChannel, [&] {
    for (const Channel& ch : channels_) summary_record(Op::kChannel, encode(ch));
  });
  group(Op::kStatistics, [&] {
    std::vector<std::uint8_t> r;
    Put p(&r);
    p.u64(stats_.messages).u16(static_cast<std::uint16_t>(schemas_.size()));
    p.u32(static_cast<std::uint32_t>(channels_.size())).u32(0);  // attachments
    p.u32(static_cast<std::uint32_t>(metadata_indexes_.size()));
    p.u32(static_cast<std::uint32_t>(chunk_indexes_.size()));
    p.u64(stats_.messages == 0 ? 0 : message_start_ns_).u64(message_end_ns_);
    std::vector<std::uint8_t> counts;
    Put q(&counts);
    for (const auto& [id, n] : channel_counts_) q.u16(id).u64(n);
    p.u32(static_cast<std::uint32_t>(counts.size())).raw(counts.data(), counts.size());
    summary_record(Op::kStatistics, r);
  });
  group(Op::kChunkIndex, [&] {
    for (const auto& ix : chunk_indexes_) {
      std::vector<std::uint8_t> r;
      Put p(&r);
      p.u64(ix->start_ns).u64(ix->end_ns).u64(ix->chunk_offset).u64(ix->chunk_length);
      std::vector<std::uint8_t> offsets;
      Put q(&offsets);
      for (const auto& [id, off] : ix->message_index_offsets) q.u16(id).u64(off);
      p.u32(static_cast<std::uint32_t>(offsets.size())).raw(offsets.data(), offsets.size());
      p.u64(ix->message_index_length).str(to_string(options_.compression));
      p.u64(ix->compressed_size).u64(ix->uncompressed_size);
      summary_record(Op::kChunkIndex, r);
    }
  });
  group(Op::kMetadataIndex, [&] {
    for (const MetadataIndex& m : metadata_indexes_) {
      std::vector<std::uint8_t> r;
      Put(&r).u64(m.offset).u64(m.length).str(m.name);
      summary_record(Op::kMetadataIndex, r);
    }
  });
  const std::uint64_t summary_offset_start = stats_.bytes_written;
  for (const Group& g : groups) {
    std::vector<std::uint8_t> r;
    Put(&r).u8(g.opcode).u64(g.start).u64(g.length);
    summary_record(Op::kSummaryOffset, r);
  }
  // Footer: the summary CRC covers the summary, the summary offsets and the footer up to
  // (not including) the CRC itself.
  std::vector<std::uint8_t> footer_prefix;
  Put(&footer_prefix).u8(Op::kFooter).u64(8 + 8 + 4).u64(summary_start).u64(summary_offset_start);
  summary_crc = crc32(footer_prefix, summary_crc);
  write_bytes(footer_prefix);
  std::vector<std::uint8_t> tail;
  Put(&tail).u32(summary_crc).raw(detail::kMagic, sizeof detail::kMagic);
  write_bytes(tail);
  closed_ = true;
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    throw McapError("cannot finish " + path_.string() + ": " + std::strerror(errno));
  }
}

}  // namespace tofpilot::ground::mcap
