#include "lunar/common/mcap_writer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace lunar {
namespace {

std::uint64_t le(const std::vector<std::uint8_t>& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) {
    v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  }
  return v;
}

TEST(McapWriterTest, WritesMagicRecordsAndFooterThatParseBack) {
  const auto path = std::filesystem::temp_directory_path() / "lunar_mcap_test.mcap";
  {
    McapWriter w;
    ASSERT_TRUE(w.open(path.string()));
    const auto sid = w.add_schema("lunar::msg::X", "omgidl", "struct X { double a; };");
    const auto cid = w.add_channel(sid, "lunar/X", "cdr");
    const std::uint8_t payload[4] = {1, 2, 3, 4};
    ASSERT_TRUE(w.write_message(cid, 7, 5000, 5000, payload, sizeof payload));
    ASSERT_TRUE(w.close());
  }
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  ASSERT_GT(b.size(), 16u);
  EXPECT_EQ(std::memcmp(b.data(), magic, 8), 0);
  EXPECT_EQ(std::memcmp(b.data() + b.size() - 8, magic, 8), 0);
  // Walk the records: Header, Schema, Channel, Message, DataEnd, Footer.
  std::vector<int> ops;
  std::size_t at = 8;
  std::uint64_t message_seq = 0;
  while (at + 9 <= b.size() - 8) {
    const int op = b[at];
    const std::uint64_t len = le(b, at + 1, 8);
    if (op == 0x05) {
      EXPECT_EQ(le(b, at + 9, 2), 0u);              // channel id
      message_seq = le(b, at + 11, 4);             // sequence
      EXPECT_EQ(le(b, at + 15, 8), 5000u);         // log time
      EXPECT_EQ(len, 2u + 4u + 8u + 8u + 4u);       // fields + payload
    }
    ops.push_back(op);
    at += 9 + len;
  }
  EXPECT_EQ(at, b.size() - 8);
  EXPECT_EQ(ops, (std::vector<int>{0x01, 0x03, 0x04, 0x05, 0x0F, 0x02}));
  EXPECT_EQ(message_seq, 7u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace lunar
