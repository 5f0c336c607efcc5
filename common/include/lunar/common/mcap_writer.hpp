#pragma once
/// Minimal MCAP writer (https://mcap.dev/spec, major version 0): unchunked data section with
/// Header, Schema, Channel and Message records, then DataEnd, Footer and the closing magic.
/// Message payloads are the CDR bytes of each DDS sample; schemas are omgidl text, so Foxglove
/// and the mcap CLI read the file directly.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace lunar {

class McapWriter {
 public:
  McapWriter() = default;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  ~McapWriter();

  /// Opens path for writing and writes the magic and the Header record. False on I/O error.
  bool open(const std::string& path, const std::string& profile = "", const std::string& library = "lunar-monitor");

  /// Adds a schema (name, encoding such as "omgidl", text) and returns its id (>= 1).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Adds a channel on topic with message encoding (e.g. "cdr") and returns its id.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& encoding);
  /// Writes one message; times in ns. False on I/O error.
  bool write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, const void* data, std::size_t size);
  /// Pushes buffered bytes to the OS.
  void flush();
  /// Writes DataEnd, Footer and the closing magic, and closes. Idempotent.
  bool close();

  bool is_open() const { return file_ != nullptr; }
  std::uint64_t messages_written() const { return messages_; }

 private:
  bool write_record(std::uint8_t opcode, const std::vector<std::uint8_t>& body);
  std::FILE* file_ = nullptr;
  std::uint16_t next_schema_ = 1;
  std::uint16_t next_channel_ = 0;
  std::uint64_t messages_ = 0;
  bool ok_ = true;
  std::vector<std::uint8_t> scratch_;
};

}  // namespace lunar
