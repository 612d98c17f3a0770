// SPDX-License-Identifier: Apache-2.0
// The MCAP writer and reader: round trips in every compression, crash safety (a file whose
// writer never closed), and damaged files: every problem named with its offset, everything
// intact recovered. (tests/mcap_third_party_test checks our files with @mcap/core.)
#include "tofpilot/ground/mcap.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>

namespace tofpilot::ground::mcap {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("tofpilot_mcap_" + std::to_string(::getpid()) + "_" + name);
}

std::vector<std::uint8_t> bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> payload(std::uint32_t i) {
  std::vector<std::uint8_t> p(40 + i % 17);
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<std::uint8_t>(i * 31 + k);
  return p;
}

// Writes `n` messages alternating over two channels; chunks of ~chunk bytes.
void write_file(const std::filesystem::path& path, Compression c, std::uint32_t n,
                std::size_t chunk = 1024, bool close = true) {
  WriterOptions o;
  o.compression = c;
  o.chunk_size_bytes = chunk;
  auto w = std::make_unique<Writer>(path, o);
  const std::string idl = "module m { struct A { uint8 x; }; };";
  const std::uint16_t s = w->add_schema(
      "m::A", "omgidl", std::span(reinterpret_cast<const std::uint8_t*>(idl.data()), idl.size()));
  const std::uint16_t a = w->add_channel(s, "tofpilot/a", "cdr", {{"qos", "reliability: true"}});
  const std::uint16_t b = w->add_channel(s, "tofpilot/b", "cdr", {});
  w->add_metadata("tofpilot", {{"vendor", "fastdds"}, {"world", "wall"}});
  for (std::uint32_t i = 0; i < n; ++i) {
    w->write(i % 2 == 0 ? a : b, i, 1000 + i * 10ULL, 500 + i * 10ULL, payload(i));
  }
  if (close) {
    w->close();
  } else {
    w->flush_chunk();
    // The copy taken while it is open is what a kill -9 leaves on disk; then it closes as
    // usual (the destructor).
    std::filesystem::copy_file(path, path.string() + ".crash",
                               std::filesystem::copy_options::overwrite_existing);
  }
}

void expect_messages(const File& f, std::uint32_t first, std::uint32_t count) {
  ASSERT_GE(f.messages.size(), count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const Message& m = f.messages[i];
    ASSERT_EQ(m.sequence, first + i);
    EXPECT_EQ(m.log_time_ns, 1000 + (first + i) * 10ULL);
    EXPECT_EQ(m.publish_time_ns, 500 + (first + i) * 10ULL);
    const auto want = payload(first + i);
    ASSERT_TRUE(std::equal(m.data.begin(), m.data.end(), want.begin(), want.end()));
  }
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, WritesAndReadsBack) {
  const auto path = temp_path("rt_" + std::string(to_string(GetParam())));
  write_file(path, GetParam(), 500);
  const File f = File::read(path);
  for (const Problem& p : f.problems) ADD_FAILURE() << p.offset << ": " << p.what;
  EXPECT_TRUE(f.intact());
  EXPECT_TRUE(f.has_summary);
  EXPECT_EQ(f.summary_message_count, 500U);
  EXPECT_EQ(f.messages_lost(), 0U);
  EXPECT_GT(f.chunks, 10U);
  ASSERT_EQ(f.channels.size(), 2U);
  EXPECT_EQ(f.channels.at(1).topic, "tofpilot/a");
  EXPECT_EQ(f.channels.at(1).metadata.at("qos"), "reliability: true");
  ASSERT_NE(f.schema_of(f.channels.at(2)), nullptr);
  EXPECT_EQ(f.schema_of(f.channels.at(2))->encoding, "omgidl");
  EXPECT_EQ(f.metadata.at("tofpilot").at("world"), "wall");
  expect_messages(f, 0, 500);
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kLz4,
                                           Compression::kZstd),
                         [](const auto& param_info) {
                           return param_info.param == Compression::kNone
                                      ? std::string("none")
                                      : std::string(to_string(param_info.param));
                         });

TEST(Mcap, CompressionNames) {
  EXPECT_EQ(parse_compression("zstd"), Compression::kZstd);
  EXPECT_EQ(parse_compression("lz4"), Compression::kLz4);
  EXPECT_EQ(parse_compression("none"), Compression::kNone);
  EXPECT_FALSE(parse_compression("gzip"));
}

TEST(Mcap, AnUnclosedFileKeepsEveryFlushedChunk) {
  const auto path = temp_path("crash");
  write_file(path, Compression::kZstd, 300, 1024, /*close=*/false);
  const File f = File::read(path.string() + ".crash");
  EXPECT_FALSE(f.has_summary);
  ASSERT_EQ(f.problems.size(), 1U);
  EXPECT_NE(f.problems[0].what.find("no footer"), std::string::npos);
  EXPECT_EQ(f.messages.size(), 300U);
  expect_messages(f, 0, 300);
  std::filesystem::remove(path);
  std::filesystem::remove(path.string() + ".crash");
}

// Cut the file anywhere: never a crash, a "truncated" problem at or before the cut, and every
// message read is intact and in order from the first.
TEST(Mcap, TruncatedAnywhereRecoversTheCompleteChunks) {
  const auto path = temp_path("trunc");
  write_file(path, Compression::kLz4, 200, 700);
  const std::vector<std::uint8_t> whole = bytes_of(path);
  std::size_t previous = 0;
  for (std::size_t cut = 0; cut < whole.size(); cut += 37) {
    const File f = File::parse({whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut)});
    ASSERT_FALSE(f.problems.empty()) << "cut at " << cut;
    EXPECT_LE(f.problems.back().offset, cut);
    const auto n = static_cast<std::uint32_t>(f.messages.size());
    expect_messages(f, 0, n);
    EXPECT_GE(n, previous) << "a longer prefix never yields fewer messages";
    previous = n;
  }
  EXPECT_EQ(previous, 200U);  // the last cuts lose only the summary
  std::filesystem::remove(path);
}

TEST(Mcap, WrongMagicIsNamed) {
  const File f = File::parse({'P', 'K', 3, 4, 0, 0, 0, 0, 0, 0});
  ASSERT_EQ(f.problems.size(), 1U);
  EXPECT_EQ(f.problems[0].offset, 0U);
  EXPECT_NE(f.problems[0].what.find("not an MCAP file"), std::string::npos);
  EXPECT_TRUE(f.messages.empty());
}

// A flipped byte inside one uncompressed chunk: that chunk is lost (CRC), the others kept,
// and the data section CRC names the damage too.
TEST(Mcap, BadChunkCrcLosesOnlyThatChunk) {
  const auto path = temp_path("crc");
  write_file(path, Compression::kNone, 200, 1024);
  std::vector<std::uint8_t> b = bytes_of(path);
  const auto target = payload(101);  // inside some middle chunk
  const auto it = std::search(b.begin(), b.end(), target.begin(), target.end());
  ASSERT_NE(it, b.end());
  *(it + 5) ^= 0xFF;
  const File f = File::parse(b);
  EXPECT_EQ(f.chunks_lost, 1U);
  EXPECT_GT(f.messages_lost(), 0U);
  EXPECT_EQ(f.messages.size() + f.messages_lost(), 200U);
  bool chunk_named = false;
  bool data_crc_named = false;
  for (const Problem& p : f.problems) {
    chunk_named |= p.what.find("CRC mismatch") != std::string::npos &&
                   p.what.find("chunk at offset " + std::to_string(p.offset)) == 0;
    data_crc_named |= p.what.find("data section CRC mismatch") != std::string::npos;
  }
  EXPECT_TRUE(chunk_named);
  EXPECT_TRUE(data_crc_named);
  // Everything before and after the bad chunk is there, in order.
  std::uint32_t expected = 0;
  for (const Message& m : f.messages) {
    if (m.sequence != expected) {
      EXPECT_GT(m.sequence, 101U);  // the gap is the lost chunk, which held message 101
      EXPECT_LE(expected, 101U);
      expected = m.sequence;
    }
    ++expected;
  }
  EXPECT_EQ(expected, 200U);
  std::filesystem::remove(path);
}

TEST(Mcap, UndecompressableChunkIsNamed) {
  const auto path = temp_path("zstdbad");
  write_file(path, Compression::kZstd, 50, 1 << 20);  // one chunk
  std::vector<std::uint8_t> b = bytes_of(path);
  // The zstd frame magic 28 B5 2F FD starts the compressed records; damage the frame after it.
  const std::uint8_t zmagic[] = {0x28, 0xB5, 0x2F, 0xFD};
  const auto it = std::search(b.begin(), b.end(), std::begin(zmagic), std::end(zmagic));
  ASSERT_NE(it, b.end());
  for (int k = 4; k < 12; ++k) *(it + k) = 0xFF;
  const File f = File::parse(b);
  EXPECT_EQ(f.chunks_lost, 1U);
  EXPECT_TRUE(f.messages.empty());
  EXPECT_EQ(f.messages_lost(), 50U);
  ASSERT_FALSE(f.problems.empty());
  EXPECT_NE(f.problems[0].what.find("zstd"), std::string::npos) << f.problems[0].what;
  std::filesystem::remove(path);
}

TEST(Mcap, UnknownSchemaAndChannelAreNamed) {
  const auto path = temp_path("refs");
  {
    Writer w(path, {});
    const std::uint16_t ch = w.add_channel(9, "tofpilot/x", "cdr", {});  // schema 9: none
    w.write(ch, 0, 1, 1, payload(0));
    w.write(7, 1, 2, 2, payload(1));  // channel 7: never defined
    w.close();
  }
  const File f = File::read(path);
  ASSERT_EQ(f.problems.size(), 2U);
  EXPECT_NE(f.problems[0].what.find("refers to schema 9, which the file does not define"),
            std::string::npos);
  EXPECT_NE(f.problems[1].what.find("1 messages on channel 7"), std::string::npos);
  EXPECT_EQ(f.messages.size(), 1U);
  std::filesystem::remove(path);
}

TEST(Mcap, UnwritablePathThrowsNamingIt) {
  try {
    Writer w("/nonexistent-dir/x.mcap", {});
    FAIL();
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos);
  }
  EXPECT_THROW((void)File::read("/nonexistent-dir/x.mcap"), McapError);
}

}  // namespace
}  // namespace tofpilot::ground::mcap
