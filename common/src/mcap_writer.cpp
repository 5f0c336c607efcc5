#include "lunar/common/mcap_writer.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>

#include "mcap_records.hpp"

namespace lunar {
namespace {

using namespace mcap_records;  // NOLINT(google-build-using-namespace): the format's names

void put_le(std::vector<std::uint8_t>& b, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
}
void put_str(std::vector<std::uint8_t>& b, const std::string& s) {
  put_le(b, s.size(), 4);
  b.insert(b.end(), s.begin(), s.end());
}
/// Map<string, string>: uint32 byte length, then the pairs.
void put_map(std::vector<std::uint8_t>& b, const std::map<std::string, std::string>& m) {
  std::vector<std::uint8_t> pairs;
  for (const auto& [k, v] : m) {
    put_str(pairs, k);
    put_str(pairs, v);
  }
  put_le(b, pairs.size(), 4);
  b.insert(b.end(), pairs.begin(), pairs.end());
}
/// Map<uint16, uint64>: uint32 byte length, then the pairs.
void put_map(std::vector<std::uint8_t>& b, const std::map<std::uint16_t, std::uint64_t>& m) {
  put_le(b, m.size() * 10, 4);
  for (const auto& [k, v] : m) {
    put_le(b, k, 2);
    put_le(b, v, 8);
  }
}
std::uint32_t crc32_of(std::uint32_t crc, const void* data, std::size_t size) {
  return static_cast<std::uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), size));
}

}  // namespace

McapWriter::~McapWriter() {
  close();
  ZSTD_freeCCtx(zstd_);
}

bool McapWriter::fail(const char* what) {
  if (ok_) {
    ok_ = false;
    error_ = path_ + ": " + what + ": " + std::strerror(errno != 0 ? errno : EIO);
  }
  return false;
}

bool McapWriter::open(const std::string& path, const McapWriterOptions& options) {
  close();
  reset();
  path_ = path;
  options_ = options;
  errno = 0;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    return fail("cannot open for writing");
  }
  if (options_.compression == McapCompression::kZstd && zstd_ == nullptr) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) {
      errno = ENOMEM;
      return fail("cannot create the zstd context");
    }
  }
  chunk_.reserve(options_.chunk_size + 4096);
  write_bytes(kMagic, sizeof kMagic);
  std::vector<std::uint8_t> body;
  put_str(body, options_.profile);
  put_str(body, options_.library);
  if (!write_record(kHeader, body)) {
    return false;
  }
  errno = 0;
  return std::fflush(file_) == 0 || fail("write");
}

void McapWriter::reset() {
  ok_ = true;
  error_.clear();
  offset_ = 0;
  data_crc_ = 0;
  summary_crc_ = 0;
  in_data_section_ = true;
  in_summary_ = false;
  stats_ = {};
  next_schema_ = 1;
  next_channel_ = 0;
  schema_records_.clear();
  channel_records_.clear();
  channel_counts_.clear();
  first_ns_ = UINT64_MAX;
  last_ns_ = 0;
  chunk_indexes_.clear();
  attachment_indexes_.clear();
  metadata_indexes_.clear();
  chunk_.clear();
  chunk_start_ns_ = UINT64_MAX;
  chunk_end_ns_ = 0;
  chunk_entries_.clear();
}

bool McapWriter::write_bytes(const void* data, std::size_t size) {
  if (!ok_ || file_ == nullptr) {
    return false;
  }
  errno = 0;
  if (size > 0 && std::fwrite(data, 1, size, file_) != size) {
    return fail("write");
  }
  offset_ += size;
  stats_.file_bytes = offset_;
  if (in_data_section_) {
    data_crc_ = crc32_of(data_crc_, data, size);
  }
  if (in_summary_) {
    summary_crc_ = crc32_of(summary_crc_, data, size);
  }
  return true;
}

bool McapWriter::write_record(std::uint8_t opcode, const std::vector<std::uint8_t>& body) {
  std::uint8_t head[kRecordHead];
  head[0] = opcode;
  const std::uint64_t len = body.size();
  for (int i = 0; i < 8; ++i) {
    head[1 + i] = static_cast<std::uint8_t>(len >> (8 * i));
  }
  return write_bytes(head, sizeof head) && write_bytes(body.data(), body.size());
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  const std::uint16_t id = next_schema_++;
  std::vector<std::uint8_t> body;
  put_le(body, id, 2);
  put_str(body, name);
  put_str(body, encoding);
  put_str(body, data);  // uint32 length-prefixed bytes
  write_record(kSchema, body);
  schema_records_.push_back(std::move(body));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const std::uint16_t id = next_channel_++;
  std::vector<std::uint8_t> body;
  put_le(body, id, 2);
  put_le(body, schema_id, 2);
  put_str(body, topic);
  put_str(body, encoding);
  put_map(body, metadata);
  write_record(kChannel, body);
  channel_records_.push_back(std::move(body));
  return id;
}

bool McapWriter::add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata) {
  std::vector<std::uint8_t> body;
  put_str(body, name);
  put_map(body, metadata);
  const std::uint64_t at = offset_;
  if (!write_record(kMetadata, body)) {
    return false;
  }
  metadata_indexes_.push_back({at, offset_ - at, 0, 0, 0, name, ""});
  return true;
}

bool McapWriter::add_attachment(const std::string& name, const std::string& media_type, std::uint64_t log_time_ns,
                                std::uint64_t create_time_ns, const std::string& data) {
  std::vector<std::uint8_t> body;
  put_le(body, log_time_ns, 8);
  put_le(body, create_time_ns, 8);
  put_str(body, name);
  put_str(body, media_type);
  put_le(body, data.size(), 8);  // uint64 length-prefixed bytes
  body.insert(body.end(), data.begin(), data.end());
  put_le(body, crc32_of(0, body.data(), body.size()), 4);  // of every field before it
  const std::uint64_t at = offset_;
  if (!write_record(kAttachment, body)) {
    return false;
  }
  attachment_indexes_.push_back({at, offset_ - at, log_time_ns, create_time_ns, data.size(), name, media_type});
  return true;
}

bool McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, const void* data, std::size_t size) {
  if (!ok_ || file_ == nullptr || channel_id >= next_channel_) {
    return false;
  }
  const std::uint64_t at = chunk_.size();
  chunk_.push_back(kMessage);
  put_le(chunk_, 2 + 4 + 8 + 8 + size, 8);
  put_le(chunk_, channel_id, 2);
  put_le(chunk_, sequence, 4);
  put_le(chunk_, log_time_ns, 8);
  put_le(chunk_, publish_time_ns, 8);
  const auto* p = static_cast<const std::uint8_t*>(data);
  chunk_.insert(chunk_.end(), p, p + size);
  auto& entries = chunk_entries_[channel_id];
  entries.push_back(log_time_ns);
  entries.push_back(at);
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  first_ns_ = std::min(first_ns_, log_time_ns);
  last_ns_ = std::max(last_ns_, log_time_ns);
  ++channel_counts_[channel_id];
  ++stats_.messages;
  return chunk_.size() < options_.chunk_size || write_chunk();
}

bool McapWriter::write_chunk() {
  if (!ok_ || chunk_.empty()) {
    return ok_;
  }
  const bool zstd = options_.compression == McapCompression::kZstd;
  const std::uint8_t* records = chunk_.data();
  std::size_t records_size = chunk_.size();
  if (zstd) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compressCCtx(zstd_, compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(),
                                            options_.zstd_level);
    if (ZSTD_isError(n) != 0U) {
      ok_ = false;
      error_ = path_ + ": zstd compression failed: " + ZSTD_getErrorName(n);
      return false;
    }
    records = compressed_.data();
    records_size = n;
  }
  // Chunk: start, end, uncompressed size, uncompressed CRC, compression, uint64-prefixed records.
  scratch_.clear();
  put_le(scratch_, chunk_start_ns_, 8);
  put_le(scratch_, chunk_end_ns_, 8);
  put_le(scratch_, chunk_.size(), 8);
  put_le(scratch_, crc32_of(0, chunk_.data(), chunk_.size()), 4);
  put_str(scratch_, zstd ? "zstd" : "");
  put_le(scratch_, records_size, 8);
  ChunkIndex ci{chunk_start_ns_, chunk_end_ns_, offset_, 0, 0, records_size, chunk_.size(), {}};
  std::uint8_t head[kRecordHead];
  head[0] = kChunk;
  const std::uint64_t len = scratch_.size() + records_size;
  for (int i = 0; i < 8; ++i) {
    head[1 + i] = static_cast<std::uint8_t>(len >> (8 * i));
  }
  write_bytes(head, sizeof head);
  write_bytes(scratch_.data(), scratch_.size());
  write_bytes(records, records_size);
  ci.length = offset_ - ci.offset;
  // One Message Index per channel in the chunk: (log time, offset in the uncompressed records).
  const std::uint64_t indexes_at = offset_;
  for (auto& [channel, entries] : chunk_entries_) {
    if (entries.empty()) {
      continue;
    }
    scratch_.clear();
    put_le(scratch_, channel, 2);
    put_le(scratch_, entries.size() * 8, 4);
    for (const std::uint64_t v : entries) {
      put_le(scratch_, v, 8);
    }
    ci.message_index_offsets[channel] = offset_;
    write_record(kMessageIndex, scratch_);
    entries.clear();
  }
  ci.message_index_length = offset_ - indexes_at;
  ++stats_.chunks;
  stats_.uncompressed_bytes += chunk_.size();
  stats_.compressed_bytes += records_size;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_start_ns_ = UINT64_MAX;
  chunk_end_ns_ = 0;
  // The whole chunk goes to the OS now: a kill from here on cannot lose it.
  errno = 0;
  if (ok_ && std::fflush(file_) != 0) {
    return fail("write");
  }
  return ok_;
}

bool McapWriter::flush() {
  if (file_ == nullptr) {
    return false;
  }
  if (!chunk_.empty()) {
    return write_chunk();  // which hands the file's buffer to the OS
  }
  errno = 0;
  if (ok_ && std::fflush(file_) != 0) {
    return fail("write");
  }
  return ok_;
}

bool McapWriter::write_summary() {
  const std::uint64_t summary_start = offset_;
  in_summary_ = true;
  summary_crc_ = 0;
  std::vector<std::pair<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>>> groups;
  const auto group = [&](std::uint8_t opcode, std::uint64_t start) {
    if (offset_ > start) {
      groups.push_back({opcode, {start, offset_ - start}});
    }
  };
  std::uint64_t at = offset_;
  for (const auto& b : schema_records_) {
    write_record(kSchema, b);
  }
  group(kSchema, at);
  at = offset_;
  for (const auto& b : channel_records_) {
    write_record(kChannel, b);
  }
  group(kChannel, at);
  at = offset_;
  std::vector<std::uint8_t> body;
  put_le(body, stats_.messages, 8);
  put_le(body, schema_records_.size(), 2);
  put_le(body, channel_records_.size(), 4);
  put_le(body, attachment_indexes_.size(), 4);
  put_le(body, metadata_indexes_.size(), 4);
  put_le(body, chunk_indexes_.size(), 4);
  put_le(body, stats_.messages > 0 ? first_ns_ : 0, 8);
  put_le(body, stats_.messages > 0 ? last_ns_ : 0, 8);
  put_map(body, channel_counts_);
  write_record(kStatistics, body);
  group(kStatistics, at);
  at = offset_;
  for (const auto& ci : chunk_indexes_) {
    body.clear();
    put_le(body, ci.start_ns, 8);
    put_le(body, ci.end_ns, 8);
    put_le(body, ci.offset, 8);
    put_le(body, ci.length, 8);
    put_map(body, ci.message_index_offsets);
    put_le(body, ci.message_index_length, 8);
    put_str(body, options_.compression == McapCompression::kZstd ? "zstd" : "");
    put_le(body, ci.compressed, 8);
    put_le(body, ci.uncompressed, 8);
    write_record(kChunkIndex, body);
  }
  group(kChunkIndex, at);
  at = offset_;
  for (const auto& ai : attachment_indexes_) {
    body.clear();
    put_le(body, ai.offset, 8);
    put_le(body, ai.length, 8);
    put_le(body, ai.log_time_ns, 8);
    put_le(body, ai.create_time_ns, 8);
    put_le(body, ai.data_size, 8);
    put_str(body, ai.name);
    put_str(body, ai.media_type);
    write_record(kAttachmentIndex, body);
  }
  group(kAttachmentIndex, at);
  at = offset_;
  for (const auto& mi : metadata_indexes_) {
    body.clear();
    put_le(body, mi.offset, 8);
    put_le(body, mi.length, 8);
    put_str(body, mi.name);
    write_record(kMetadataIndex, body);
  }
  group(kMetadataIndex, at);
  // Summary Offset section: where each group of the summary starts, and its length.
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& [opcode, range] : groups) {
    body.clear();
    put_le(body, opcode, 1);
    put_le(body, range.first, 8);
    put_le(body, range.second, 8);
    write_record(kSummaryOffset, body);
  }
  // Footer: its CRC covers the summary, the summary offsets and the Footer up to the CRC.
  body.clear();
  body.push_back(kFooter);
  put_le(body, 8 + 8 + 4, 8);
  put_le(body, summary_start, 8);
  put_le(body, summary_offset_start, 8);
  write_bytes(body.data(), body.size());
  in_summary_ = false;
  body.clear();
  put_le(body, summary_crc_, 4);
  write_bytes(body.data(), body.size());
  return write_bytes(kMagic, sizeof kMagic);
}

bool McapWriter::close() {
  if (file_ == nullptr) {
    return ok_;
  }
  write_chunk();
  // Data End: the CRC of every byte before it (the magic and the Header included).
  in_data_section_ = false;
  std::vector<std::uint8_t> body;
  put_le(body, data_crc_, 4);
  write_record(kDataEnd, body);
  write_summary();
  errno = 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed) {
    fail("close");
  }
  return ok_;
}

}  // namespace lunar
