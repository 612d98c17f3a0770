// SPDX-License-Identifier: Apache-2.0
// MCAP files (https://mcap.dev/spec, major version 0): a writer with chunks (zstd, lz4 or
// none), message indexes, a summary (schemas, channels, statistics, chunk and metadata
// indexes, summary offsets) and CRCs; and a reader that recovers everything intact from a
// damaged file and names every problem with its byte offset. No MCAP library is packaged for
// Debian 12, so this is ours (~600 lines); files are checked in CI by @mcap/core.
//
// Crash safety: schema and channel records go to disk when added, each chunk is written with
// its message indexes and flushed when it closes. After a kill -9 a file holds every message
// of every closed chunk, and both standard stream readers and ours read them.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tofpilot/host/error.hpp"

namespace tofpilot::ground::mcap {

/// A file cannot be created, written or opened (path and errno text in the message).
class McapError : public Error {
 public:
  using Error::Error;
};

enum class Compression : std::uint8_t { kNone, kLz4, kZstd };
[[nodiscard]] std::string_view to_string(Compression c) noexcept;  ///< "", "lz4", "zstd"
/// "none" / "" , "lz4", "zstd"; nullopt otherwise.
[[nodiscard]] std::optional<Compression> parse_compression(std::string_view s) noexcept;

using Metadata = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::vector<std::uint8_t> data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0 = no schema
  std::string topic;
  std::string message_encoding;
  Metadata metadata;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  /// A chunk is closed and written once its records reach this size (uncompressed).
  std::size_t chunk_size_bytes = 1U << 20;
  int zstd_level = 1;   ///< fast: a recorder must keep up with its input
  std::string profile;  ///< header profile ("" = none; eProsima writes "ros2")
  std::string library = "tofpilot";
};

struct WriterStats {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t bytes_written = 0;       ///< to the file so far
  std::uint64_t uncompressed_bytes = 0;  ///< chunk records before compression
};

class Writer {
 public:
  /// Creates (or truncates) `path` and writes the magic and header.
  /// @throws McapError naming the path when it cannot be created.
  Writer(const std::filesystem::path& path, WriterOptions options);
  /// Closes the file if close() was not called (errors are then only logged to stderr).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Ids start at 1. Written to disk at once. @throws McapError on a write error.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::uint8_t> data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, const Metadata& metadata);
  /// A Metadata record (e.g. where and how the recording was made). Written at once.
  void add_metadata(std::string_view name, const Metadata& metadata);

  /// Appends a message to the open chunk; writes the chunk when it is full.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);
  /// Writes the open chunk (if any) and flushes the file: a crash after this loses nothing
  /// written before it.
  void flush_chunk();
  /// Last chunk, Data End (with the data section CRC), summary, footer, magic; flushes and
  /// closes. @throws McapError on a write error.
  void close();

  [[nodiscard]] const WriterStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::uint64_t open_chunk_bytes() const noexcept { return chunk_records_.size(); }

 private:
  struct ChunkIndex;
  void put_record(std::uint8_t opcode, const std::vector<std::uint8_t>& content);  ///< data section
  /// Writes one record and continues `crc` over it (the data section's or the summary's).
  void put_record(std::uint8_t opcode, const std::vector<std::uint8_t>& content,
                  std::uint32_t* crc);
  void write_bytes(std::span<const std::uint8_t> bytes);

  std::filesystem::path path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  std::uint32_t data_crc_ = 0;  ///< running CRC of everything before Data End
  WriterStats stats_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  struct MetadataIndex {
    std::uint64_t offset;
    std::uint64_t length;
    std::string name;
  };
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<std::unique_ptr<ChunkIndex>> chunk_indexes_;
  // the open chunk
  std::vector<std::uint8_t> chunk_records_;
  std::uint64_t chunk_start_ns_ = 0;
  std::uint64_t chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  // statistics
  std::uint64_t message_start_ns_ = UINT64_MAX;
  std::uint64_t message_end_ns_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
};

/// One message of a read file. `data` points into the File that read it.
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::uint8_t> data;
  std::uint64_t record_offset = 0;  ///< the record (or the chunk holding it) in the file
};

/// Something wrong in a file, at a byte offset from its start.
struct Problem {
  std::uint64_t offset = 0;
  std::string what;
};

/// A whole MCAP file, read and checked. Reading never throws for bad content: whatever is
/// intact is kept and every problem is listed.
class File {
 public:
  File() = default;
  File(File&&) = default;
  File& operator=(File&&) = default;
  File(const File&) = delete;  // messages point into this object's buffers
  File& operator=(const File&) = delete;

  /// @throws McapError when the file cannot be opened or read.
  static File read(const std::filesystem::path& path);
  /// Reads bytes already in memory (fuzzing, tests).
  static File parse(std::vector<std::uint8_t> bytes);

  std::string profile;
  std::string library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;  ///< in file order
  std::map<std::string, Metadata> metadata;
  std::vector<Problem> problems;
  bool has_summary = false;  ///< closed properly: summary and footer found
  std::optional<std::uint64_t> summary_message_count;  ///< from the Statistics record
  std::uint64_t size_bytes = 0;
  std::uint64_t chunks = 0;
  std::uint64_t chunks_lost = 0;  ///< unreadable chunks (bad CRC, compression, framing)
  std::map<std::string, std::uint64_t> chunk_compressions;  ///< chunks per compression ("" = none)

  /// Messages the file says it holds but could not be read (when the summary tells).
  [[nodiscard]] std::uint64_t messages_lost() const noexcept;
  /// No problem at all.
  [[nodiscard]] bool intact() const noexcept { return problems.empty(); }
  /// Messages sorted by log time (stable: file order among equal times).
  [[nodiscard]] std::vector<const Message*> by_log_time() const;
  /// The schema of a channel, if the file defines it.
  [[nodiscard]] const Schema* schema_of(const Channel& channel) const;

 private:
  std::vector<std::uint8_t> bytes_;
  std::deque<std::vector<std::uint8_t>> chunk_buffers_;  ///< decompressed chunks
  friend class Parser;
};

/// CRC-32 (IEEE, as MCAP uses), continuing from `crc` (0 to start).
[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

}  // namespace tofpilot::ground::mcap
