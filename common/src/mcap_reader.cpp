#include "lunar/common/mcap_reader.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "mcap_records.hpp"

namespace lunar {
namespace {

using namespace mcap_records;  // NOLINT(google-build-using-namespace): the format's names
constexpr std::uint64_t kFooterRecord = kRecordHead + 8 + 8 + 4;
/// A chunk's records uncompressed: more than this is refused (ours are 1 MiB).
constexpr std::uint64_t kMaxChunkBytes = 1ULL << 30U;

const char* record_name(std::uint8_t op) {
  switch (op) {
    case kHeader:
      return "Header";
    case kFooter:
      return "Footer";
    case kSchema:
      return "Schema";
    case kChannel:
      return "Channel";
    case kMessage:
      return "Message";
    case kChunk:
      return "Chunk";
    case kMessageIndex:
      return "Message Index";
    case kChunkIndex:
      return "Chunk Index";
    case kAttachment:
      return "Attachment";
    case kAttachmentIndex:
      return "Attachment Index";
    case kStatistics:
      return "Statistics";
    case kMetadata:
      return "Metadata";
    case kMetadataIndex:
      return "Metadata Index";
    case kSummaryOffset:
      return "Summary Offset";
    case kDataEnd:
      return "Data End";
    default:
      return "unknown";
  }
}

std::uint32_t crc32_of(const std::uint8_t* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32_z(0, data, size));
}

/// Thrown inside this file only, caught in read_mcap: the first thing wrong.
struct Bad {
  std::uint64_t offset;
  std::string what;
};

/// Fields of one record's body; `base` is the body's offset in the file, for errors.
class Fields {
 public:
  Fields(std::span<const std::uint8_t> body, std::uint64_t base, const char* record)
      : body_(body), base_(base), record_(record) {}

  std::uint64_t uint(int bytes, const char* field) {
    need(static_cast<std::uint64_t>(bytes), field);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      v |= static_cast<std::uint64_t>(body_[at_ + static_cast<std::size_t>(i)]) << (8U * static_cast<unsigned>(i));
    }
    at_ += static_cast<std::size_t>(bytes);
    return v;
  }
  std::uint8_t u8(const char* f) { return static_cast<std::uint8_t>(uint(1, f)); }
  std::uint16_t u16(const char* f) { return static_cast<std::uint16_t>(uint(2, f)); }
  std::uint32_t u32(const char* f) { return static_cast<std::uint32_t>(uint(4, f)); }
  std::uint64_t u64(const char* f) { return uint(8, f); }

  /// Bytes with a length prefix of len_bytes (4 or 8).
  std::span<const std::uint8_t> bytes(int len_bytes, const char* field) {
    const std::uint64_t at = base_ + at_;
    const std::uint64_t n = uint(len_bytes, field);
    if (n > body_.size() - at_) {
      throw Bad{at, std::string(record_) + " record: " + field + ": length " + std::to_string(n) +
                        " runs past the record's end (" + std::to_string(body_.size() - at_) + " bytes left)"};
    }
    const auto out = body_.subspan(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return out;
  }
  std::string str(const char* field) {
    const auto b = bytes(4, field);
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  std::map<std::string, std::string> string_map(const char* field) {
    const std::uint64_t start = base_ + at_ + 4;  // the pairs, after their length prefix
    Fields pairs(bytes(4, field), start, record_);
    std::map<std::string, std::string> out;
    while (!pairs.done()) {
      std::string k = pairs.str(field);
      out[std::move(k)] = pairs.str(field);
    }
    return out;
  }
  std::map<std::uint16_t, std::uint64_t> id_map(const char* field) {
    const std::uint64_t start = base_ + at_ + 4;
    Fields pairs(bytes(4, field), start, record_);
    std::map<std::uint16_t, std::uint64_t> out;
    while (!pairs.done()) {
      const std::uint16_t k = pairs.u16(field);
      out[k] = pairs.u64(field);
    }
    return out;
  }
  std::span<const std::uint8_t> rest() {
    const auto out = body_.subspan(at_);
    at_ = body_.size();
    return out;
  }
  bool done() const { return at_ == body_.size(); }
  std::uint64_t offset() const { return base_ + at_; }

 private:
  void need(std::uint64_t n, const char* field) const {
    if (n > body_.size() - at_) {
      throw Bad{base_ + at_, std::string(record_) + " record: " + field + " runs past the record's end (" +
                                 std::to_string(body_.size() - at_) + " bytes left, " + std::to_string(n) + " needed)"};
    }
  }

  std::span<const std::uint8_t> body_;
  std::uint64_t base_;
  const char* record_;
  std::size_t at_ = 0;
};

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}

class Reader {
 public:
  Reader(std::span<const std::uint8_t> file, const McapMessageHandler& on_message, McapReadResult& r)
      : file_(file), on_message_(on_message), r_(r) {}

  void run() {
    r_.file_bytes = file_.size();
    if (file_.empty()) {
      r_.truncated = true;
      throw Bad{0, "the file is empty"};
    }
    if (file_.size() < sizeof kMagic || std::memcmp(file_.data(), kMagic, sizeof kMagic) != 0) {
      if (file_.size() < sizeof kMagic && std::memcmp(file_.data(), kMagic, file_.size()) == 0) {
        r_.truncated = true;
        throw Bad{file_.size(), "the file ends inside the magic (" + std::to_string(file_.size()) + " of 8 bytes)"};
      }
      throw Bad{0, "not an MCAP file: the magic \\x89MCAP0\\r\\n is missing"};
    }
    std::uint64_t at = sizeof kMagic;
    bool header = false;
    while (true) {
      if (at == file_.size()) {
        r_.truncated = true;
        throw Bad{at, r_.data_end ? "the file ends after Data End: no summary or footer"
                                  : "the file ends before Data End (cut at a record's boundary)"};
      }
      const auto [op, body, body_at] = record(at, file_.size());
      if (!header && op != kHeader) {
        throw Bad{at, std::string("the first record is ") + record_name(op) + ", not Header"};
      }
      if (r_.data_end) {
        // after Data End: the summary (or the footer at once)
        summary_from(at);
        return;
      }
      switch (op) {
        case kHeader: {
          if (header) {
            throw Bad{at, "a second Header record"};
          }
          header = true;
          Fields f(body, body_at, "Header");
          r_.profile = f.str("profile");
          r_.library = f.str("library");
          break;
        }
        case kChunk:
          chunk(at, body, body_at);
          break;
        case kDataEnd: {
          Fields f(body, body_at, "Data End");
          const std::uint32_t crc = f.u32("data_section_crc");
          if (crc != 0) {
            const std::uint32_t got = crc32_of(file_.data(), static_cast<std::size_t>(at));
            if (got != crc) {
              throw Bad{body_at,
                        "Data End: the data section's CRC is " + hex32(got) + ", the record says " + hex32(crc)};
            }
          }
          r_.data_end = true;
          break;
        }
        case kFooter:
          throw Bad{at, "a Footer before Data End"};
        default:
          data_record(op, at, body, body_at, false);
          break;
      }
      at = body_at + body.size();
    }
  }

 private:
  struct Rec {
    std::uint8_t op;
    std::span<const std::uint8_t> body;
    std::uint64_t body_at;
  };

  /// The record at `at` of a region ending at `end` (file offsets).
  Rec record(std::uint64_t at, std::uint64_t end) {
    if (end - at < kRecordHead) {
      r_.truncated = end == file_.size();
      throw Bad{at, "the file ends inside a record's opcode and length (" + std::to_string(end - at) + " of 9 bytes)"};
    }
    const std::uint8_t op = file_[static_cast<std::size_t>(at)];
    std::uint64_t len = 0;
    for (unsigned i = 0; i < 8; ++i) {
      len |= static_cast<std::uint64_t>(file_[static_cast<std::size_t>(at + 1 + i)]) << (8U * i);
    }
    const std::uint64_t body_at = at + kRecordHead;
    if (len > end - body_at) {
      r_.truncated = end == file_.size();
      throw Bad{at, std::string(r_.truncated ? "the file ends inside a " : "") + record_name(op) + " record of " +
                        std::to_string(len) + " bytes (" + std::to_string(end - body_at) + " left" +
                        (r_.truncated ? ")" : " before the region's end)")};
    }
    return {op, file_.subspan(static_cast<std::size_t>(body_at), static_cast<std::size_t>(len)), body_at};
  }

  /// Schema, Channel, Message, Metadata, Attachment and the indexes of the data section (or of a
  /// chunk: in_chunk); `at` is the record's file offset (inside a chunk: the chunk's).
  void data_record(std::uint8_t op, std::uint64_t at, std::span<const std::uint8_t> body, std::uint64_t body_at,
                   bool in_chunk) {
    switch (op) {
      case kSchema: {
        Fields f(body, body_at, "Schema");
        McapSchemaRecord s;
        s.id = f.u16("id");
        s.name = f.str("name");
        s.encoding = f.str("encoding");
        const auto d = f.bytes(4, "data");
        s.data.assign(reinterpret_cast<const char*>(d.data()), d.size());
        if (s.id == 0) {
          throw Bad{body_at, "Schema record: id 0 is reserved (no schema)"};
        }
        const auto it = r_.schemas.find(s.id);
        if (it != r_.schemas.end() && (it->second.name != s.name || it->second.data != s.data)) {
          throw Bad{body_at, "Schema record: id " + std::to_string(s.id) + " again, with other content"};
        }
        r_.schemas[s.id] = std::move(s);
        break;
      }
      case kChannel: {
        Fields f(body, body_at, "Channel");
        McapChannelRecord c;
        c.id = f.u16("id");
        c.schema_id = f.u16("schema_id");
        c.topic = f.str("topic");
        c.message_encoding = f.str("message_encoding");
        c.metadata = f.string_map("metadata");
        if (c.schema_id != 0 && r_.schemas.count(c.schema_id) == 0) {
          throw Bad{body_at, "Channel record: topic " + c.topic + ": schema " + std::to_string(c.schema_id) +
                                 " was not defined before it"};
        }
        const auto it = r_.channels.find(c.id);
        if (it != r_.channels.end() && (it->second.topic != c.topic || it->second.schema_id != c.schema_id)) {
          throw Bad{body_at, "Channel record: id " + std::to_string(c.id) + " again, with other content"};
        }
        r_.channels[c.id] = std::move(c);
        break;
      }
      case kMessage: {
        Fields f(body, body_at, "Message");
        McapMessageView m;
        m.channel_id = f.u16("channel_id");
        m.sequence = f.u32("sequence");
        m.log_time_ns = f.u64("log_time");
        m.publish_time_ns = f.u64("publish_time");
        m.data = f.rest();
        if (r_.channels.count(m.channel_id) == 0) {
          throw Bad{at, "Message record: channel " + std::to_string(m.channel_id) + " was not defined before it"};
        }
        auto& c = r_.counts[m.channel_id];
        if (c.messages == 0 || m.log_time_ns < c.first_ns) {
          c.first_ns = m.log_time_ns;
        }
        if (c.messages == 0 || m.log_time_ns > c.last_ns) {
          c.last_ns = m.log_time_ns;
        }
        ++c.messages;
        c.bytes += m.data.size();
        if (r_.messages == 0 || m.log_time_ns < r_.first_ns) {
          r_.first_ns = m.log_time_ns;
        }
        if (r_.messages == 0 || m.log_time_ns > r_.last_ns) {
          r_.last_ns = m.log_time_ns;
        }
        ++r_.messages;
        ++chunk_messages_;
        if (on_message_) {
          on_message_(m);
        }
        break;
      }
      case kMetadata: {
        Fields f(body, body_at, "Metadata");
        McapMetadataRecord md;
        md.name = f.str("name");
        md.metadata = f.string_map("metadata");
        r_.metadata.push_back(std::move(md));
        break;
      }
      case kAttachment: {
        Fields f(body, body_at, "Attachment");
        McapAttachmentRecord a;
        a.log_time_ns = f.u64("log_time");
        a.create_time_ns = f.u64("create_time");
        a.name = f.str("name");
        a.media_type = f.str("media_type");
        const auto d = f.bytes(8, "data");
        const std::uint64_t crc_at = f.offset();
        const std::uint32_t crc = f.u32("crc");
        if (crc != 0) {
          const std::uint32_t got = crc32_of(body.data(), static_cast<std::size_t>(crc_at - body_at));
          if (got != crc) {
            throw Bad{crc_at, "Attachment " + a.name + ": CRC " + hex32(got) + ", the record says " + hex32(crc)};
          }
        }
        a.data.assign(reinterpret_cast<const char*>(d.data()), d.size());
        r_.attachments.push_back(std::move(a));
        break;
      }
      case kMessageIndex:
      case kChunkIndex:
      case kAttachmentIndex:
      case kMetadataIndex:
      case kStatistics:
      case kSummaryOffset:
        if (in_chunk) {
          throw Bad{at, std::string("a ") + record_name(op) + " record inside a chunk"};
        }
        break;  // indexes in the data section: the summary's are the ones checked
      case kChunk:
      case kHeader:
      case kDataEnd:
      case kFooter:
        throw Bad{at, std::string("a ") + record_name(op) + " record inside a chunk"};
      default:
        break;  // an unknown opcode: skipped, as the spec says
    }
  }

  void chunk(std::uint64_t at, std::span<const std::uint8_t> body, std::uint64_t body_at) {
    Fields f(body, body_at, "Chunk");
    McapChunkInfo ci;
    ci.offset = at;
    ci.start_ns = f.u64("message_start_time");
    ci.end_ns = f.u64("message_end_time");
    ci.uncompressed_bytes = f.u64("uncompressed_size");
    const std::uint32_t crc = f.u32("uncompressed_crc");
    ci.compression = f.str("compression");
    const std::uint64_t records_at = f.offset() + 8;
    const auto records = f.bytes(8, "records");
    ci.compressed_bytes = records.size();
    if (ci.uncompressed_bytes > kMaxChunkBytes) {
      throw Bad{body_at + 16, "Chunk: uncompressed_size " + std::to_string(ci.uncompressed_bytes) + " over the " +
                                  std::to_string(kMaxChunkBytes) + " bytes this reader takes"};
    }
    std::span<const std::uint8_t> data;
    if (ci.compression.empty()) {
      if (records.size() != ci.uncompressed_bytes) {
        throw Bad{body_at + 16, "Chunk: uncompressed_size " + std::to_string(ci.uncompressed_bytes) + " but " +
                                    std::to_string(records.size()) + " bytes of records, uncompressed"};
      }
      data = records;
    } else if (ci.compression == "zstd") {
      buffer_.resize(static_cast<std::size_t>(ci.uncompressed_bytes));
      const std::size_t n = ZSTD_decompress(buffer_.data(), buffer_.size(), records.data(), records.size());
      if (ZSTD_isError(n) != 0U) {
        throw Bad{records_at, std::string("Chunk: zstd: ") + ZSTD_getErrorName(n)};
      }
      if (n != ci.uncompressed_bytes) {
        throw Bad{records_at, "Chunk: zstd gave " + std::to_string(n) + " bytes, uncompressed_size says " +
                                  std::to_string(ci.uncompressed_bytes)};
      }
      data = buffer_;
    } else {
      throw Bad{body_at + 28, "Chunk: compression '" + ci.compression + "' (this reader takes zstd and none)"};
    }
    if (crc != 0 && crc32_of(data.data(), data.size()) != crc) {
      throw Bad{body_at + 24, "Chunk: the records' CRC is " + hex32(crc32_of(data.data(), data.size())) +
                                  ", the chunk says " + hex32(crc)};
    }
    // The records inside: their offsets are in the uncompressed data; an error names the chunk's
    // offset in the file and the record's in the chunk.
    chunk_messages_ = 0;
    std::uint64_t k = 0;
    while (k < data.size()) {
      const std::uint64_t left = data.size() - k;
      if (left < kRecordHead) {
        throw Bad{at, "Chunk: a record's opcode and length cut at uncompressed byte " + std::to_string(k)};
      }
      const std::uint8_t op = data[static_cast<std::size_t>(k)];
      std::uint64_t len = 0;
      for (unsigned i = 0; i < 8; ++i) {
        len |= static_cast<std::uint64_t>(data[static_cast<std::size_t>(k + 1 + i)]) << (8U * i);
      }
      if (len > left - kRecordHead) {
        throw Bad{at, std::string("Chunk: a ") + record_name(op) + " record of " + std::to_string(len) +
                          " bytes at uncompressed byte " + std::to_string(k) + " runs past the chunk's end"};
      }
      const auto rec = data.subspan(static_cast<std::size_t>(k + kRecordHead), static_cast<std::size_t>(len));
      try {
        data_record(op, at, rec, 0, true);
      } catch (Bad& b) {
        // offsets inside the chunk's data are not file offsets: name both
        throw Bad{at, "Chunk, record at uncompressed byte " + std::to_string(k) + ": " + b.what};
      }
      k += kRecordHead + len;
    }
    ci.messages = chunk_messages_;
    r_.chunks.push_back(std::move(ci));
  }

  /// The summary from `at` (just after Data End), the Footer and the closing magic.
  void summary_from(std::uint64_t at) {
    if (file_.size() < at + kFooterRecord + sizeof kMagic) {
      r_.truncated = true;
      throw Bad{at, "the file ends in the summary or the footer (" + std::to_string(file_.size() - at) +
                        " bytes after Data End)"};
    }
    const std::uint64_t magic_at = file_.size() - sizeof kMagic;
    if (std::memcmp(file_.data() + magic_at, kMagic, sizeof kMagic) != 0) {
      r_.truncated = true;
      throw Bad{magic_at, "no closing magic: the file ends in its summary or footer"};
    }
    const std::uint64_t footer_at = magic_at - kFooterRecord;
    const auto [fop, fbody, fbody_at] = record(footer_at, magic_at);
    if (fop != kFooter || fbody.size() != 20) {
      throw Bad{footer_at, "no Footer record before the closing magic"};
    }
    Fields ff(fbody, fbody_at, "Footer");
    const std::uint64_t summary_start = ff.u64("summary_start");
    const std::uint64_t summary_offset_start = ff.u64("summary_offset_start");
    const std::uint32_t summary_crc = ff.u32("summary_crc");
    const std::uint64_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_at;
    if (summary_start != 0 && summary_start != at) {
      throw Bad{fbody_at, "Footer: summary_start " + std::to_string(summary_start) + ", but the summary starts at " +
                              std::to_string(at) + " (after Data End)"};
    }
    if (summary_offset_start != 0 && (summary_offset_start < at || summary_offset_start > footer_at)) {
      throw Bad{fbody_at + 8, "Footer: summary_offset_start " + std::to_string(summary_offset_start) + " outside [" +
                                  std::to_string(at) + ", " + std::to_string(footer_at) + "]"};
    }
    if (summary_crc != 0 && summary_start != 0) {
      const std::uint32_t got =
          crc32_of(file_.data() + summary_start, static_cast<std::size_t>(footer_at + 9 + 16 - summary_start));
      if (got != summary_crc) {
        throw Bad{fbody_at + 16,
                  "Footer: the summary's CRC is " + hex32(got) + ", the footer says " + hex32(summary_crc)};
      }
    }
    std::map<std::uint64_t, const McapChunkInfo*> chunks;
    for (const auto& c : r_.chunks) {
      chunks[c.offset] = &c;
    }
    std::uint64_t chunk_indexes = 0;
    std::uint64_t k = at;
    while (k < footer_at) {
      const std::uint64_t end = k < summary_end ? summary_end : footer_at;
      const auto [op, body, body_at] = record(k, end);
      Fields f(body, body_at, record_name(op));
      switch (op) {
        case kSchema: {
          const std::uint16_t id = f.u16("id");
          const std::string name = f.str("name");
          if (r_.schemas.count(id) == 0 || r_.schemas[id].name != name) {
            throw Bad{k, "summary: Schema " + std::to_string(id) + " (" + name + ") is not the data section's"};
          }
          break;
        }
        case kChannel: {
          const std::uint16_t id = f.u16("id");
          f.u16("schema_id");
          const std::string topic = f.str("topic");
          if (r_.channels.count(id) == 0 || r_.channels[id].topic != topic) {
            throw Bad{k, "summary: Channel " + std::to_string(id) + " (" + topic + ") is not the data section's"};
          }
          break;
        }
        case kStatistics: {
          McapStatistics s;
          s.message_count = f.u64("message_count");
          s.schema_count = f.u16("schema_count");
          s.channel_count = f.u32("channel_count");
          s.attachment_count = f.u32("attachment_count");
          s.metadata_count = f.u32("metadata_count");
          s.chunk_count = f.u32("chunk_count");
          s.message_start_ns = f.u64("message_start_time");
          s.message_end_ns = f.u64("message_end_time");
          s.channel_message_counts = f.id_map("channel_message_counts");
          if (s.message_count != r_.messages) {
            throw Bad{k, "Statistics: message_count " + std::to_string(s.message_count) + ", the data section holds " +
                             std::to_string(r_.messages)};
          }
          if (s.chunk_count != r_.chunks.size()) {
            throw Bad{k, "Statistics: chunk_count " + std::to_string(s.chunk_count) + ", the data section holds " +
                             std::to_string(r_.chunks.size())};
          }
          for (const auto& [id, n] : s.channel_message_counts) {
            const std::uint64_t have = r_.counts.count(id) != 0 ? r_.counts[id].messages : 0;
            if (have != n) {
              throw Bad{k, "Statistics: channel " + std::to_string(id) + " has " + std::to_string(n) +
                               " messages, the data section " + std::to_string(have)};
            }
          }
          if (r_.messages > 0 && (s.message_start_ns != r_.first_ns || s.message_end_ns != r_.last_ns)) {
            throw Bad{k, "Statistics: time range [" + std::to_string(s.message_start_ns) + ", " +
                             std::to_string(s.message_end_ns) + "] is not the messages' [" +
                             std::to_string(r_.first_ns) + ", " + std::to_string(r_.last_ns) + "]"};
          }
          r_.statistics = std::move(s);
          break;
        }
        case kChunkIndex: {
          const std::uint64_t start = f.u64("message_start_time");
          const std::uint64_t end_ns = f.u64("message_end_time");
          const std::uint64_t offset = f.u64("chunk_start_offset");
          const auto it = chunks.find(offset);
          if (it == chunks.end()) {
            throw Bad{k, "Chunk Index: no chunk at byte " + std::to_string(offset)};
          }
          if (it->second->start_ns != start || it->second->end_ns != end_ns) {
            throw Bad{k, "Chunk Index: the chunk at byte " + std::to_string(offset) + " has another time range"};
          }
          ++chunk_indexes;
          break;
        }
        case kSummaryOffset: {
          f.u8("group_opcode");
          const std::uint64_t start = f.u64("group_start");
          const std::uint64_t len = f.u64("group_length");
          if (start < at || start > footer_at || len > footer_at - start) {
            throw Bad{k, "Summary Offset: group [" + std::to_string(start) + ", +" + std::to_string(len) +
                             ") outside the summary"};
          }
          break;
        }
        case kAttachmentIndex:
        case kMetadataIndex:
          break;
        case kMessage:
        case kChunk:
        case kHeader:
        case kDataEnd:
        case kFooter:
          throw Bad{k, std::string("a ") + record_name(op) + " record in the summary"};
        default:
          break;
      }
      k = body_at + body.size();
    }
    if (chunk_indexes != 0 && chunk_indexes != r_.chunks.size()) {
      throw Bad{at, "summary: " + std::to_string(chunk_indexes) + " chunk indexes for " +
                        std::to_string(r_.chunks.size()) + " chunks"};
    }
    r_.complete = true;
  }

  std::span<const std::uint8_t> file_;
  const McapMessageHandler& on_message_;
  McapReadResult& r_;
  std::vector<std::uint8_t> buffer_;  ///< a chunk's records, uncompressed
  std::uint64_t chunk_messages_ = 0;
};

}  // namespace

std::string McapReadError::line(const std::string& path) const {
  return path + ": byte " + std::to_string(offset) + ": " + what;
}

McapReadResult read_mcap(std::span<const std::uint8_t> file, const McapMessageHandler& on_message) {
  McapReadResult r;
  try {
    Reader(file, on_message, r).run();
  } catch (const Bad& b) {
    r.error = McapReadError{b.offset, b.what};
  }
  return r;
}

McapReadResult read_mcap_file(const std::string& path, std::vector<std::uint8_t>& storage,
                              const McapMessageHandler& on_message) {
  storage.clear();
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    McapReadResult r;
    r.error = McapReadError{0, std::string("cannot open: ") + std::strerror(errno)};
    return r;
  }
  std::uint8_t buf[1U << 16U];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    storage.insert(storage.end(), buf, buf + n);
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) {
    McapReadResult r;
    r.error = McapReadError{storage.size(), std::string("read error: ") + std::strerror(err)};
    return r;
  }
  return read_mcap(storage, on_message);
}

}  // namespace lunar
