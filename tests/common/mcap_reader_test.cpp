#include "lunar/common/mcap_reader.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "lunar/common/mcap_writer.hpp"

namespace lunar {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Sent {
  std::uint16_t channel;
  std::uint32_t seq;
  std::uint64_t log_ns, pub_ns;
  std::string data;
};

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A recording of two channels, `n` messages, small chunks (several of them); what was sent.
Bytes make_file(const std::string& name, McapCompression compression, int n, std::vector<Sent>* sent,
                std::vector<std::uint64_t>* chunk_ends = nullptr) {
  const auto path = std::filesystem::path(::testing::TempDir()) / name;
  McapWriter w;
  McapWriterOptions o;
  o.compression = compression;
  o.chunk_size = 2048;
  EXPECT_TRUE(w.open(path.string(), o));
  const auto s = w.add_schema("lunar::msg::A", "omgidl", "module lunar { module msg { struct A { long x; }; }; };");
  const auto a = w.add_channel(s, "lunar/A", "cdr", {{"k", "v"}});
  const auto b = w.add_channel(s, "lunar/B", "cdr");
  EXPECT_TRUE(w.add_metadata("lunar_run", {{"scenario", "test"}, {"mode", "lockstep"}}));
  EXPECT_TRUE(w.add_attachment("scenario.yaml", "application/yaml", 0, 5, "name: test\n"));
  std::uint64_t size_before = 0;
  for (int i = 0; i < n; ++i) {
    Sent m{i % 3 == 0 ? b : a, static_cast<std::uint32_t>(i + 1), 1000ULL * static_cast<std::uint64_t>(i) + 7,
           5000ULL + static_cast<std::uint64_t>(i), std::string(20 + (i % 50), static_cast<char>('a' + i % 26))};
    EXPECT_TRUE(w.write_message(m.channel, m.seq, m.log_ns, m.pub_ns, m.data.data(), m.data.size()));
    if (sent != nullptr) {
      sent->push_back(m);
    }
    if (chunk_ends != nullptr && w.stats().chunks > size_before) {
      size_before = w.stats().chunks;
      chunk_ends->push_back(w.stats().file_bytes);
    }
  }
  EXPECT_TRUE(w.close());
  return read_file(path);
}

TEST(McapReaderTest, ReadsBackWhatTheWriterWroteZstdAndStored) {
  for (const auto compression : {McapCompression::kZstd, McapCompression::kNone}) {
    std::vector<Sent> sent;
    const Bytes f = make_file("rt.mcap", compression, 500, &sent);
    std::vector<Sent> got;
    const McapReadResult r = read_mcap(f, [&](const McapMessageView& m) {
      got.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns,
                     std::string(reinterpret_cast<const char*>(m.data.data()), m.data.size())});
    });
    ASSERT_FALSE(r.error) << r.error->line("rt.mcap");
    EXPECT_TRUE(r.complete);
    EXPECT_TRUE(r.data_end);
    EXPECT_FALSE(r.truncated);
    EXPECT_EQ(r.library, "lunar-monitor");
    ASSERT_EQ(got.size(), sent.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].channel, sent[i].channel);
      EXPECT_EQ(got[i].seq, sent[i].seq);
      EXPECT_EQ(got[i].log_ns, sent[i].log_ns);
      EXPECT_EQ(got[i].pub_ns, sent[i].pub_ns);
      EXPECT_EQ(got[i].data, sent[i].data);
    }
    ASSERT_EQ(r.channels.size(), 2U);
    EXPECT_EQ(r.channels.at(0).topic, "lunar/A");
    EXPECT_EQ(r.channels.at(0).metadata.at("k"), "v");
    EXPECT_EQ(r.schemas.at(r.channels.at(0).schema_id).name, "lunar::msg::A");
    EXPECT_EQ(r.counts.at(1).messages, 167U);  // i % 3 == 0 of 0..499
    EXPECT_EQ(r.counts.at(0).messages, 333U);
    EXPECT_EQ(r.first_ns, 7U);
    EXPECT_EQ(r.last_ns, 499007U);
    ASSERT_TRUE(r.statistics);
    EXPECT_EQ(r.statistics->message_count, 500U);
    EXPECT_GT(r.chunks.size(), 3U);
    std::uint64_t in_chunks = 0;
    for (const auto& c : r.chunks) {
      in_chunks += c.messages;
      EXPECT_EQ(c.compression, compression == McapCompression::kZstd ? "zstd" : "");
    }
    EXPECT_EQ(in_chunks, 500U);
    ASSERT_EQ(r.metadata.size(), 1U);
    EXPECT_EQ(r.metadata[0].metadata.at("scenario"), "test");
    ASSERT_EQ(r.attachments.size(), 1U);
    EXPECT_EQ(r.attachments[0].data, "name: test\n");
  }
}

TEST(McapReaderTest, ACutFileReadsUpToItsLastCompleteChunkAtEveryCut) {
  std::vector<Sent> sent;
  std::vector<std::uint64_t> chunk_ends;  // file size after each chunk was written (before its indexes)
  const Bytes f = make_file("cut.mcap", McapCompression::kZstd, 300, &sent, &chunk_ends);
  const McapReadResult whole = read_mcap(f, {});
  ASSERT_FALSE(whole.error);
  ASSERT_GT(whole.chunks.size(), 2U);
  for (std::size_t cut = 0; cut < f.size(); ++cut) {
    const std::span<const std::uint8_t> part(f.data(), cut);
    std::uint64_t n = 0;
    const McapReadResult r = read_mcap(part, [&](const McapMessageView&) { ++n; });
    ASSERT_TRUE(r.error) << "cut at " << cut;
    EXPECT_TRUE(r.truncated) << "cut at " << cut << ": " << r.error->what;
    EXPECT_LE(r.error->offset, cut);
    EXPECT_FALSE(r.complete);
    // every chunk that ends before the cut is read, whole
    std::uint64_t expect = 0;
    for (const auto& c : whole.chunks) {
      const std::uint64_t chunk_end =
          c.offset + 9 + (c.compressed_bytes + 8 + 8 + 8 + 4 + 4 + c.compression.size() + 8);
      if (chunk_end <= cut) {
        expect += c.messages;
      }
    }
    EXPECT_EQ(n, expect) << "cut at " << cut;
    EXPECT_EQ(r.messages, expect);
  }
}

/// Offset of the first record with this opcode at or after `from` (top level).
std::size_t find_record(const Bytes& f, std::uint8_t op, std::size_t from = 8) {
  std::size_t at = from;
  while (at + 9 <= f.size()) {
    std::uint64_t len = 0;
    for (int i = 0; i < 8; ++i) {
      len |= static_cast<std::uint64_t>(f[at + 1 + static_cast<std::size_t>(i)]) << (8 * i);
    }
    if (f[at] == op) {
      return at;
    }
    at += 9 + static_cast<std::size_t>(len);
  }
  return 0;
}

TEST(McapReaderTest, CorruptionIsNamedWithItsByteOffset) {
  const Bytes good = make_file("bad.mcap", McapCompression::kZstd, 200, nullptr);
  const std::size_t chunk = find_record(good, 0x06);
  ASSERT_GT(chunk, 0U);
  {  // a byte of the compressed records flipped: zstd or the CRC says so, at that chunk
    Bytes f = good;
    f[chunk + 9 + 60] ^= 0x40U;
    const McapReadResult r = read_mcap(f, {});
    ASSERT_TRUE(r.error);
    EXPECT_FALSE(r.truncated);
    EXPECT_GE(r.error->offset, chunk);
    EXPECT_LT(r.error->offset, chunk + 100);
    EXPECT_NE(r.error->what.find("Chunk"), std::string::npos) << r.error->what;
  }
  {  // a record length beyond the file
    Bytes f = good;
    f[chunk + 8] = 0x7F;
    const McapReadResult r = read_mcap(f, {});
    ASSERT_TRUE(r.error);
    EXPECT_EQ(r.error->offset, chunk);
    EXPECT_NE(r.error->what.find("Chunk record of"), std::string::npos) << r.error->what;
  }
  {  // the Data End CRC
    Bytes f = good;
    const std::size_t de = find_record(good, 0x0F);
    ASSERT_GT(de, 0U);
    f[3] = 'X';  // inside the magic: the magic check says so first
    EXPECT_EQ(read_mcap(f, {}).error->offset, 0U);
    f = good;
    f[find_record(good, 0x01) + 9 + 4] ^= 1U;  // the Header's profile text
    const McapReadResult r = read_mcap(f, {});
    ASSERT_TRUE(r.error);
    EXPECT_EQ(r.error->offset, de + 9);
    EXPECT_NE(r.error->what.find("data section's CRC"), std::string::npos) << r.error->what;
  }
  {  // the Statistics in the summary: a count that is not the data section's (CRC fixed up)
    Bytes f = good;
    const std::size_t de = find_record(good, 0x0F);
    const std::size_t st = find_record(good, 0x0B, de);
    ASSERT_GT(st, 0U);
    f[st + 9] ^= 1U;  // message_count
    // the footer's summary CRC: recomputed so that only the statistics are wrong
    const std::size_t footer = f.size() - 8 - 29;
    std::uint64_t summary_start = 0;
    for (int i = 0; i < 8; ++i) {
      summary_start |= static_cast<std::uint64_t>(f[footer + 9 + static_cast<std::size_t>(i)]) << (8 * i);
    }
    const auto crc = static_cast<std::uint32_t>(crc32_z(0, f.data() + summary_start, footer + 25 - summary_start));
    for (int i = 0; i < 4; ++i) {
      f[footer + 25 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
    }
    const McapReadResult r = read_mcap(f, {});
    ASSERT_TRUE(r.error);
    EXPECT_EQ(r.error->offset, st);
    EXPECT_NE(r.error->what.find("message_count 201"), std::string::npos) << r.error->what;
    // without the fix-up, the summary CRC says it first
    f[footer + 25] ^= 1U;
    EXPECT_NE(read_mcap(f, {}).error->what.find("summary's CRC"), std::string::npos);
  }
  {  // not an MCAP at all, and an empty file
    const Bytes junk = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'};
    EXPECT_NE(read_mcap(junk, {}).error->what.find("not an MCAP"), std::string::npos);
    const McapReadResult r = read_mcap(std::span<const std::uint8_t>(), {});
    ASSERT_TRUE(r.error);
    EXPECT_TRUE(r.truncated);
  }
  EXPECT_EQ(McapReadError({12, "what"}).line("f.mcap"), "f.mcap: byte 12: what");
}

// Fuzz (seeded, under ASan/UBSan in CI): bytes flipped, overwritten with 0xFF/0x00, spans
// deleted or duplicated, cut anywhere. The reader never crashes nor loops; an error's offset is in
// the file; it never reads more messages than were written.
TEST(McapReaderFuzzTest, MutatedFilesGiveAnErrorOrTheirMessagesNeverACrash) {
  const Bytes good = make_file("fuzz.mcap", McapCompression::kZstd, 120, nullptr);
  const Bytes stored = make_file("fuzz0.mcap", McapCompression::kNone, 120, nullptr);
  std::mt19937_64 rng(20261220);
  int errors = 0;
  for (int iter = 0; iter < 6000; ++iter) {
    Bytes f = (iter % 2 == 0) ? good : stored;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !f.empty(); ++e) {
      const std::size_t at = rng() % f.size();
      switch (rng() % 5) {
        case 0:
          f[at] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
          break;
        case 1:
          f[at] = 0xFF;
          break;
        case 2:
          f[at] = 0x00;
          break;
        case 3:
          f.erase(f.begin() + static_cast<std::ptrdiff_t>(at),
                  f.begin() + static_cast<std::ptrdiff_t>(std::min(f.size(), at + 1 + rng() % 64)));
          break;
        default:
          f.resize(at);
          break;
      }
    }
    std::uint64_t n = 0;
    const McapReadResult r = read_mcap(f, [&](const McapMessageView& m) {
      ++n;
      ASSERT_LE(m.data.size(), f.size());
    });
    EXPECT_LE(n, 120U + 64U);  // a duplicated span cannot add many; never unbounded
    if (r.error) {
      ++errors;
      EXPECT_LE(r.error->offset, f.size()) << r.error->what;
      EXPECT_FALSE(r.error->what.empty());
    }
  }
  EXPECT_GT(errors, 5000);  // nearly every mutation is caught (CRCs)
}

}  // namespace
}  // namespace lunar
