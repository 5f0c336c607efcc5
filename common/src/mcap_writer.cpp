#include "lunar/common/mcap_writer.hpp"

#include <cstring>

namespace lunar {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum : std::uint8_t { kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kDataEnd = 0x0F };

void put_le(std::vector<std::uint8_t>& b, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
}
void put_str(std::vector<std::uint8_t>& b, const std::string& s) {
  put_le(b, s.size(), 4);
  b.insert(b.end(), s.begin(), s.end());
}

}  // namespace

McapWriter::~McapWriter() { close(); }

bool McapWriter::open(const std::string& path, const std::string& profile, const std::string& library) {
  close();
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    return false;
  }
  ok_ = std::fwrite(kMagic, 1, sizeof kMagic, file_) == sizeof kMagic;
  std::vector<std::uint8_t> body;
  put_str(body, profile);
  put_str(body, library);
  return write_record(kHeader, body) && ok_;
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const std::uint16_t id = next_schema_++;
  std::vector<std::uint8_t> body;
  put_le(body, id, 2);
  put_str(body, name);
  put_str(body, encoding);
  put_str(body, data);  // uint32 length-prefixed bytes
  write_record(kSchema, body);
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& encoding) {
  const std::uint16_t id = next_channel_++;
  std::vector<std::uint8_t> body;
  put_le(body, id, 2);
  put_le(body, schema_id, 2);
  put_str(body, topic);
  put_str(body, encoding);
  put_le(body, 0, 4);  // empty metadata map
  write_record(kChannel, body);
  return id;
}

bool McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, const void* data, std::size_t size) {
  if (file_ == nullptr) {
    return false;
  }
  scratch_.clear();
  put_le(scratch_, channel_id, 2);
  put_le(scratch_, sequence, 4);
  put_le(scratch_, log_time_ns, 8);
  put_le(scratch_, publish_time_ns, 8);
  const auto* p = static_cast<const std::uint8_t*>(data);
  scratch_.insert(scratch_.end(), p, p + size);
  ++messages_;
  return write_record(kMessage, scratch_);
}

bool McapWriter::write_record(std::uint8_t opcode, const std::vector<std::uint8_t>& body) {
  if (file_ == nullptr) {
    return false;
  }
  std::uint8_t head[9];
  head[0] = opcode;
  const std::uint64_t len = body.size();
  for (int i = 0; i < 8; ++i) {
    head[1 + i] = static_cast<std::uint8_t>(len >> (8 * i));
  }
  ok_ = ok_ && std::fwrite(head, 1, sizeof head, file_) == sizeof head;
  ok_ = ok_ && (body.empty() || std::fwrite(body.data(), 1, body.size(), file_) == body.size());
  return ok_;
}

void McapWriter::flush() {
  if (file_ != nullptr) {
    std::fflush(file_);
  }
}

bool McapWriter::close() {
  if (file_ == nullptr) {
    return ok_;
  }
  std::vector<std::uint8_t> body;
  put_le(body, 0, 4);  // data section CRC: 0 = not computed
  write_record(kDataEnd, body);
  body.clear();
  put_le(body, 0, 8);  // no summary section
  put_le(body, 0, 8);  // no summary offset section
  put_le(body, 0, 4);  // summary CRC
  write_record(kFooter, body);
  ok_ = ok_ && std::fwrite(kMagic, 1, sizeof kMagic, file_) == sizeof kMagic;
  ok_ = (std::fclose(file_) == 0) && ok_;
  file_ = nullptr;
  return ok_;
}

}  // namespace lunar
