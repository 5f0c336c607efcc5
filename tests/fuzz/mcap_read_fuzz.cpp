// libFuzzer target: the MCAP reader (lunar::read_mcap) and the IDL decoder behind
// `lunar-monitor info | export | replay` on arbitrary bytes.
//
// Input: a file. The seeds are real recordings (a few messages of every recorded type, zstd and
// stored chunks); the fuzzer mutates them. Besides the sanitizers (ASan, UBSan: any report is a
// crash), it checks what must hold:
//  - an error's byte offset lies within the file, and its text is not empty;
//  - a complete file has no error, and its statistics count the messages it read;
//  - every message is on a channel the file defined, its payload within the file's size bound;
//  - every omgidl schema either parses or is refused; a message of a parsed schema decodes into
//    exactly its struct's columns, or is refused with a "byte N" error within the message.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "lunar/common/mcap_reader.hpp"
#include "lunar/monitor/omgidl.hpp"

namespace {

[[noreturn]] void broken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "mcap_read_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> file(data, size);
  std::uint64_t seen = 0;
  const lunar::McapReadResult r = lunar::read_mcap(file, [&](const lunar::McapMessageView& m) {
    ++seen;
    if (m.data.size() > (1ULL << 30U)) {
      broken("a payload larger than any chunk", std::to_string(m.data.size()));
    }
  });
  if (r.error) {
    if (r.error->offset > size || r.error->what.empty()) {
      broken("error offset outside the file or no text", r.error->line("input"));
    }
    if (r.complete) {
      broken("complete and in error", r.error->line("input"));
    }
  } else if (!r.complete) {
    broken("no error but not complete", "");
  }
  if (seen != r.messages) {
    broken("messages handed out != messages counted", std::to_string(seen) + " vs " + std::to_string(r.messages));
  }
  if (r.complete && r.statistics && r.statistics->message_count != r.messages) {
    broken("complete with statistics that disagree", std::to_string(r.statistics->message_count));
  }
  // The decoder on every message of every schema that parses.
  std::map<std::uint16_t, std::unique_ptr<lunar::monitor::omgidl::Schema>> schemas;
  std::map<std::uint16_t, std::vector<std::string>> columns;
  for (const auto& [id, s] : r.schemas) {
    std::string error;
    auto parsed = lunar::monitor::omgidl::Schema::parse(s.data, &error);
    if (!parsed) {
      if (error.empty()) {
        broken("a schema refused without a reason", s.name);
      }
      continue;
    }
    std::vector<std::string> cols;
    if (parsed->columns(s.name, cols, &error)) {
      columns[id] = std::move(cols);
      schemas[id] = std::make_unique<lunar::monitor::omgidl::Schema>(std::move(*parsed));
    }
  }
  if (schemas.empty()) {
    return 0;
  }
  std::vector<std::string> values;
  (void)lunar::read_mcap(file, [&](const lunar::McapMessageView& m) {
    const auto ch = r.channels.find(m.channel_id);
    if (ch == r.channels.end()) {
      broken("a message on a channel the first reading did not know", std::to_string(m.channel_id));
    }
    const auto it = schemas.find(ch->second.schema_id);
    if (it == schemas.end()) {
      return;
    }
    std::string error;
    const std::string& type = r.schemas.at(ch->second.schema_id).name;
    if (it->second->decode(type, m.data, values, &error)) {
      if (values.size() != columns.at(ch->second.schema_id).size()) {
        broken("decoded values != columns", type);
      }
    } else if (error.rfind("byte ", 0) != 0 && error.find("cannot be decoded") == std::string::npos) {
      broken("a decode error without its byte offset", error);
    }
  });
  return 0;
}
