#pragma once
/// MCAP reader (https://mcap.dev/spec, major version 0) of a file held in memory, for
/// `lunar-monitor info | export | replay`: it reads in file order (a stream), every record checked,
/// and, when the file is complete, its summary too (indexed), which must agree with what the data
/// section holds. Checked: the magic at both ends, every record's length against the file and every
/// field's against its record, the chunk CRCs and sizes, zstd frames, the attachment CRCs, the
/// Data End CRC of the data section, the Footer's CRC of the summary, the summary's schemas,
/// channels, statistics and chunk indexes against the data section, message channels and channel
/// schemas that exist. Zero CRCs are "not computed" (the spec's rule).
///
/// The first thing wrong stops the reading: McapReadResult::error gives its byte offset and what it
/// was, and everything read before it stays in the result (a recording cut by a kill reads up to
/// its last complete chunk, `truncated` set). Nothing is allocated from an unchecked length.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace lunar {

struct McapSchemaRecord {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};

struct McapChannelRecord {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0: no schema
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMetadataRecord {
  std::string name;
  std::map<std::string, std::string> metadata;
};

struct McapAttachmentRecord {
  std::string name, media_type;
  std::uint64_t log_time_ns = 0, create_time_ns = 0;
  std::string data;
};

/// One message, valid during the callback only (a chunk's buffer is reused).
struct McapMessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::uint8_t> data;
};

struct McapChunkInfo {
  std::uint64_t offset = 0;  ///< of the Chunk record in the file
  std::uint64_t start_ns = 0, end_ns = 0;
  std::uint64_t compressed_bytes = 0, uncompressed_bytes = 0;
  std::uint64_t messages = 0;
  std::string compression;  ///< "zstd" or "" (none)
};

/// Messages, time range of one channel, as the data section holds them.
struct McapChannelCounts {
  std::uint64_t messages = 0;
  std::uint64_t first_ns = 0, last_ns = 0;  ///< log time [ns]
  std::uint64_t bytes = 0;                  ///< payload bytes
};

/// The summary's Statistics record.
struct McapStatistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_ns = 0, message_end_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct McapReadError {
  std::uint64_t offset = 0;  ///< byte offset in the file of what was wrong
  std::string what;
  /// "PATH: byte N: WHAT", one line.
  std::string line(const std::string& path) const;
};

struct McapReadResult {
  std::string profile, library;
  std::map<std::uint16_t, McapSchemaRecord> schemas;
  std::map<std::uint16_t, McapChannelRecord> channels;
  std::vector<McapMetadataRecord> metadata;
  std::vector<McapAttachmentRecord> attachments;
  std::vector<McapChunkInfo> chunks;
  std::map<std::uint16_t, McapChannelCounts> counts;
  std::uint64_t messages = 0;
  std::uint64_t first_ns = 0, last_ns = 0;  ///< log time range of all messages [ns]
  std::uint64_t file_bytes = 0;
  bool data_end = false;                     ///< the Data End record was read (its CRC checked)
  std::optional<McapStatistics> statistics;  ///< from the summary, checked against the data
  bool complete = false;                     ///< summary, footer and closing magic read and checked
  bool truncated = false;                    ///< the file ends before its end: error says where
  std::optional<McapReadError> error;
};

using McapMessageHandler = std::function<void(const McapMessageView&)>;

/// Reads an MCAP file held in memory; on_message (may be empty) gets every message in file order.
McapReadResult read_mcap(std::span<const std::uint8_t> file, const McapMessageHandler& on_message);

/// Loads path into storage and reads it; a file that cannot be read is an error at byte 0.
McapReadResult read_mcap_file(const std::string& path, std::vector<std::uint8_t>& storage,
                              const McapMessageHandler& on_message);

}  // namespace lunar
