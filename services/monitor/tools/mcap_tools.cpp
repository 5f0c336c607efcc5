#include "tools/mcap_tools.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "lunar/common/errors.hpp"
#include "lunar/common/mcap_reader.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/dds/waker.hpp"
#include "lunar/live/live_server.hpp"
#include "lunar/monitor/omgidl.hpp"
#include "node/monitor_node.hpp"

namespace lunar::monitor {
namespace {

constexpr const char* kTools[] = {"info", "export", "replay"};

double seconds(std::uint64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

/// The schemas of a recording, parsed once each (omgidl only); nullptr for one that is not.
class Schemas {
 public:
  explicit Schemas(const McapReadResult& r) {
    for (const auto& [id, s] : r.schemas) {
      if (s.encoding != "omgidl") {
        errors_[id] = "schema encoding '" + s.encoding + "' (omgidl is decoded)";
        continue;
      }
      std::string error;
      auto parsed = omgidl::Schema::parse(s.data, &error);
      if (!parsed) {
        errors_[id] = "schema " + s.name + ": " + error;
        continue;
      }
      parsed_.emplace(id, std::move(*parsed));
    }
  }
  const omgidl::Schema* get(std::uint16_t id) const {
    const auto it = parsed_.find(id);
    return it == parsed_.end() ? nullptr : &it->second;
  }
  std::string error(std::uint16_t id) const {
    const auto it = errors_.find(id);
    return it == errors_.end() ? "no schema" : it->second;
  }

 private:
  std::map<std::uint16_t, omgidl::Schema> parsed_;
  std::map<std::uint16_t, std::string> errors_;
};

/// Per channel, per writer (header.source): sequence numbers that jumped (gaps) or went back.
struct Gaps {
  struct Writer {
    std::uint64_t last = 0;
    std::uint64_t messages = 0;
  };
  std::map<std::string, Writer> writers;  ///< by header.source
  std::uint64_t gaps = 0;                 ///< jumps forward by more than 1
  std::uint64_t missing = 0;              ///< sequence numbers skipped by those jumps
  std::uint64_t backwards = 0;            ///< repeated or decreasing sequence numbers
  std::uint64_t undecoded = 0;            ///< messages the schema did not decode
  std::string first_error;                ///< of the first undecoded one
  bool checked = false;                   ///< the schema has header.seq and header.source
};

/// Counts gaps of one channel from each message's header.seq per header.source.
class GapCounter {
 public:
  GapCounter(const omgidl::Schema* schema, const std::string& type, Gaps& g) : schema_(schema), type_(type), g_(g) {
    if (schema_ == nullptr || !schema_->columns(type_, columns_, nullptr)) {
      return;
    }
    const auto find = [&](std::string_view name) -> std::optional<std::size_t> {
      const auto it = std::find(columns_.begin(), columns_.end(), name);
      return it == columns_.end() ? std::nullopt : std::optional<std::size_t>(it - columns_.begin());
    };
    seq_ = find("header.seq");
    source_ = find("header.source");
    g_.checked = seq_.has_value() && source_.has_value();
  }

  void add(std::span<const std::uint8_t> data, std::uint64_t log_ns) {
    if (!g_.checked) {
      return;
    }
    std::string error;
    if (!schema_->decode(type_, data, values_, &error)) {
      if (g_.undecoded++ == 0) {
        g_.first_error = fmt::format("message at {:.6f} s: {}", seconds(log_ns), error);
      }
      return;
    }
    const std::uint64_t seq = std::strtoull(values_[*seq_].c_str(), nullptr, 10);
    auto& w = g_.writers[values_[*source_]];
    if (w.messages > 0) {
      if (seq > w.last + 1) {
        ++g_.gaps;
        g_.missing += seq - w.last - 1;
      } else if (seq <= w.last) {
        ++g_.backwards;
      }
    }
    w.last = std::max(w.last, seq);
    ++w.messages;
  }

 private:
  const omgidl::Schema* schema_;
  std::string type_;
  Gaps& g_;
  std::vector<std::string> columns_;
  std::vector<std::string> values_;
  std::optional<std::size_t> seq_, source_;
};

std::string bytes_text(std::uint64_t b) {
  if (b >= 10'000'000) {
    return fmt::format("{:.1f} MB", static_cast<double>(b) / 1e6);
  }
  if (b >= 10'000) {
    return fmt::format("{:.1f} kB", static_cast<double>(b) / 1e3);
  }
  return fmt::format("{} B", b);
}

/// Prints the error line of a reading; the exit code it means (0 without an error).
int report_read_error(const std::string& path, const McapReadResult& r) {
  if (!r.error) {
    return kExitOk;
  }
  std::cerr << r.error->line(path)
            << (r.truncated && r.messages > 0
                    ? fmt::format(" (a cut recording: the {} messages before it were read)", r.messages)
                    : "")
            << "\n";
  return kExitBadInput;
}

int run_info(const std::string& path, bool json) {
  std::vector<std::uint8_t> storage;
  std::map<std::uint16_t, Gaps> gaps;
  std::map<std::uint16_t, std::unique_ptr<GapCounter>> counters;
  std::unique_ptr<Schemas> schemas;
  const McapReadResult r = read_mcap_file(path, storage, {});
  if (r.messages > 0) {
    // a second pass for the gaps, every channel and schema known (a file may define them in chunks)
    schemas = std::make_unique<Schemas>(r);
    for (const auto& [id, c] : r.channels) {
      const auto it = r.schemas.find(c.schema_id);
      counters[id] = std::make_unique<GapCounter>(schemas->get(c.schema_id),
                                                  it == r.schemas.end() ? "" : it->second.name, gaps[id]);
    }
    (void)read_mcap(storage, [&](const McapMessageView& m) { counters.at(m.channel_id)->add(m.data, m.log_time_ns); });
  }
  std::uint64_t compressed = 0;
  std::uint64_t uncompressed = 0;
  std::set<std::string> compressions;
  for (const auto& c : r.chunks) {
    compressed += c.compressed_bytes;
    uncompressed += c.uncompressed_bytes;
    compressions.insert(c.compression.empty() ? "none" : c.compression);
  }
  const std::string state = r.complete ? "complete" : (r.truncated ? "cut short" : "corrupt");
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["file_bytes"] = r.file_bytes;
    j["library"] = r.library;
    j["profile"] = r.profile;
    j["state"] = state;
    j["error"] = r.error ? nlohmann::json(r.error->line(path)) : nlohmann::json(nullptr);
    j["error_offset"] = r.error ? nlohmann::json(r.error->offset) : nlohmann::json(nullptr);
    j["messages"] = r.messages;
    j["start_s"] = seconds(r.first_ns);
    j["end_s"] = seconds(r.last_ns);
    j["chunks"] = {{"count", r.chunks.size()},
                   {"compression", std::vector<std::string>(compressions.begin(), compressions.end())},
                   {"compressed_bytes", compressed},
                   {"uncompressed_bytes", uncompressed}};
    nlohmann::json chans = nlohmann::json::array();
    for (const auto& [id, c] : r.channels) {
      const auto cnt = r.counts.count(id) != 0 ? r.counts.at(id) : McapChannelCounts{};
      const Gaps& g = gaps[id];
      const auto sit = r.schemas.find(c.schema_id);
      nlohmann::json cj = {{"id", id},
                           {"topic", c.topic},
                           {"schema", sit == r.schemas.end() ? "" : sit->second.name},
                           {"message_encoding", c.message_encoding},
                           {"messages", cnt.messages},
                           {"bytes", cnt.bytes},
                           {"first_s", seconds(cnt.first_ns)},
                           {"last_s", seconds(cnt.last_ns)},
                           {"gaps_checked", g.checked},
                           {"gaps", g.gaps},
                           {"missing", g.missing},
                           {"backwards", g.backwards},
                           {"undecoded", g.undecoded},
                           {"writers", g.writers.size()}};
      if (!g.first_error.empty()) {
        cj["first_undecoded"] = g.first_error;
      }
      chans.push_back(std::move(cj));
    }
    j["channels"] = std::move(chans);
    nlohmann::json md = nlohmann::json::object();
    for (const auto& m : r.metadata) {
      md[m.name] = m.metadata;
    }
    j["metadata"] = std::move(md);
    nlohmann::json at = nlohmann::json::array();
    for (const auto& a : r.attachments) {
      at.push_back({{"name", a.name}, {"media_type", a.media_type}, {"bytes", a.data.size()}});
    }
    j["attachments"] = std::move(at);
    std::cout << j.dump(1) << "\n";
  } else {
    std::cout << fmt::format("file         {} ({} bytes)\n", path, r.file_bytes);
    std::cout << fmt::format("written by   {}{}\n", r.library, r.profile.empty() ? "" : " (profile " + r.profile + ")");
    std::cout << fmt::format("state        {}{}\n", state,
                             r.complete ? ": summary, indexes and CRCs checked" : ": " + r.error->line(path));
    std::cout << fmt::format("time         {:.3f} .. {:.3f} s sim time ({:.3f} s)\n", seconds(r.first_ns),
                             seconds(r.last_ns), seconds(r.last_ns - r.first_ns));
    std::cout << fmt::format("messages     {} on {} channels\n", r.messages, r.channels.size());
    std::string comp;
    for (const auto& c : compressions) {
      comp += (comp.empty() ? "" : "+") + c;
    }
    std::cout << fmt::format("chunks       {} ({}): {} in the file, {} uncompressed{}\n", r.chunks.size(),
                             comp.empty() ? "-" : comp, bytes_text(compressed), bytes_text(uncompressed),
                             compressed > 0 ? fmt::format(", ratio {:.1f}", static_cast<double>(uncompressed) /
                                                                                static_cast<double>(compressed))
                                            : "");
    std::cout << fmt::format("\n{:>3}  {:<28} {:<28} {:>9} {:>10} {:>10} {:>9}  {}\n", "id", "topic", "schema",
                             "messages", "first [s]", "last [s]", "rate [Hz]", "gaps (missing) per writer");
    for (const auto& [id, c] : r.channels) {
      const auto cnt = r.counts.count(id) != 0 ? r.counts.at(id) : McapChannelCounts{};
      const Gaps& g = gaps[id];
      const auto sit = r.schemas.find(c.schema_id);
      const double span = seconds(cnt.last_ns - cnt.first_ns);
      const double rate = cnt.messages > 1 && span > 0 ? static_cast<double>(cnt.messages - 1) / span : 0.0;
      std::string gap_text = !g.checked ? "not checked (no header.seq/source)"
                                        : fmt::format("{} ({}) over {} writer{}", g.gaps, g.missing, g.writers.size(),
                                                      g.writers.size() == 1 ? "" : "s");
      if (g.backwards > 0) {
        gap_text += fmt::format(", {} back", g.backwards);
      }
      if (g.undecoded > 0) {
        gap_text += fmt::format(", {} undecoded ({})", g.undecoded, g.first_error);
      }
      std::cout << fmt::format("{:>3}  {:<28} {:<28} {:>9} {:>10.3f} {:>10.3f} {:>9.2f}  {}\n", id, c.topic,
                               sit == r.schemas.end() ? "-" : sit->second.name, cnt.messages, seconds(cnt.first_ns),
                               seconds(cnt.last_ns), rate, gap_text);
    }
    for (const auto& m : r.metadata) {
      std::cout << fmt::format("\nmetadata     {}\n", m.name);
      for (const auto& [k, v] : m.metadata) {
        std::cout << fmt::format("  {:<26} {}\n", k, v);
      }
    }
    for (const auto& a : r.attachments) {
      std::cout << fmt::format("\nattachment   {} ({}, {} bytes)\n", a.name, a.media_type, a.data.size());
    }
  }
  return report_read_error(path, r);
}

int run_export(const std::string& path, const std::string& topic, const std::string& csv) {
  std::vector<std::uint8_t> storage;
  McapReadResult r = read_mcap_file(path, storage, {});
  if (r.error && r.messages == 0 && r.channels.empty()) {
    return report_read_error(path, r);
  }
  const McapChannelRecord* channel = nullptr;
  std::string topics;
  for (const auto& [id, c] : r.channels) {
    topics += (topics.empty() ? "" : ", ") + c.topic;
    if (c.topic == topic) {
      channel = &c;
    }
  }
  if (channel == nullptr) {
    std::cerr << "lunar-monitor export: --topic " << topic << ": not in " << path << " (its topics: " << topics
              << ")\n";
    return kExitBadInput;
  }
  const Schemas schemas(r);
  const omgidl::Schema* schema = schemas.get(channel->schema_id);
  const auto sit = r.schemas.find(channel->schema_id);
  std::vector<std::string> columns;
  std::string error;
  if (schema == nullptr || sit == r.schemas.end() || !schema->columns(sit->second.name, columns, &error)) {
    std::cerr << "lunar-monitor export: " << path << ": topic " << topic
              << ": cannot decode its messages: " << (schema == nullptr ? schemas.error(channel->schema_id) : error)
              << "\n";
    return kExitBadInput;
  }
  std::ofstream file;
  if (csv != "-") {
    file.open(csv, std::ios::out | std::ios::trunc);
    if (!file) {
      std::cerr << "lunar-monitor export: " << csv << ": cannot write: " << std::strerror(errno) << "\n";
      return kExitServiceFailed;
    }
  }
  std::ostream& out = csv == "-" ? std::cout : file;
  out << "log_time_ns,publish_time_ns,sequence";
  for (const auto& c : columns) {
    out << ',' << omgidl::csv_field(c);
  }
  out << '\n';
  std::vector<std::string> values;
  std::uint64_t rows = 0;
  std::optional<std::string> bad;
  const std::string type = sit->second.name;
  const std::uint16_t id = channel->id;
  (void)read_mcap(storage, [&](const McapMessageView& m) {
    if (m.channel_id != id || bad) {
      return;
    }
    std::string e;
    if (!schema->decode(type, m.data, values, &e)) {
      bad = fmt::format("the message at {:.6f} s (sequence {}): {}", seconds(m.log_time_ns), m.sequence, e);
      return;
    }
    out << m.log_time_ns << ',' << m.publish_time_ns << ',' << m.sequence;
    for (const auto& v : values) {
      out << ',' << omgidl::csv_field(v);
    }
    out << '\n';
    ++rows;
  });
  out.flush();
  if (!out) {
    std::cerr << "lunar-monitor export: " << csv << ": write failed: " << std::strerror(errno) << "\n";
    return kExitServiceFailed;
  }
  if (file.is_open()) {
    file.close();
    if (!file) {
      std::cerr << "lunar-monitor export: " << csv << ": close failed: " << std::strerror(errno) << "\n";
      return kExitServiceFailed;
    }
  }
  if (bad) {
    std::cerr << "lunar-monitor export: " << path << ": topic " << topic << ": " << *bad << " (" << rows
              << " rows before it written)\n";
    return kExitBadInput;
  }
  std::cerr << fmt::format("lunar-monitor export: {} rows of {} ({} columns) to {}\n", rows, topic, columns.size() + 3,
                           csv == "-" ? "stdout" : csv);
  return report_read_error(path, r);
}

struct ReplayOptions {
  std::string path;
  std::string speed = "1";
  int port = 8765;
  std::string address = "127.0.0.1";
  std::string console_dir;
  bool wait_for_client = true;
  bool exit_at_end = false;
};

int run_replay(const ReplayOptions& o) {
  double speed = 0.0;  // 0: as fast as possible
  if (o.speed != "max") {
    char* end = nullptr;
    speed = std::strtod(o.speed.c_str(), &end);
    if (end == o.speed.c_str() || *end != '\0' || !(speed >= 0.1 && speed <= 100.0)) {
      std::cerr << "lunar-monitor replay: --speed " << o.speed << ": outside [0.1, 100] (or 'max')\n";
      return kExitBadInput;
    }
  }
  // Everything in memory first, in log-time order: a corrupt file is refused before anything is
  // served; a cut one is served up to where it was cut.
  std::vector<std::uint8_t> storage;
  struct Msg {
    std::uint16_t channel;
    std::uint64_t log_ns;
    std::size_t at, size;
  };
  std::vector<Msg> msgs;
  std::vector<std::uint8_t> arena;
  const McapReadResult r = read_mcap_file(o.path, storage, [&](const McapMessageView& m) {
    msgs.push_back({m.channel_id, m.log_time_ns, arena.size(), m.data.size()});
    arena.insert(arena.end(), m.data.begin(), m.data.end());
  });
  if (r.error && !r.truncated) {
    return report_read_error(o.path, r);
  }
  if (r.error) {
    report_read_error(o.path, r);
  }
  if (msgs.empty()) {
    std::cerr << "lunar-monitor replay: " << o.path << ": no messages to replay\n";
    return kExitBadInput;
  }
  std::stable_sort(msgs.begin(), msgs.end(), [](const Msg& a, const Msg& b) { return a.log_ns < b.log_ns; });
  std::vector<live::LiveChannel> channels;
  for (const auto& [id, c] : r.channels) {
    const auto sit = r.schemas.find(c.schema_id);
    channels.push_back({id, c.topic, c.message_encoding, sit == r.schemas.end() ? "" : sit->second.name,
                        sit == r.schemas.end() ? "" : sit->second.data,
                        sit == r.schemas.end() ? "" : sit->second.encoding});
  }
  live::LiveServerOptions lo;
  lo.address = o.address;
  lo.port = static_cast<std::uint16_t>(o.port);
  lo.static_dir = o.console_dir.empty() ? installed_console_dir() : std::filesystem::path(o.console_dir);
  for (const auto& m : r.metadata) {
    if (m.name == "lunar_run") {
      lo.metadata = m.metadata;
    }
  }
  lo.metadata.erase("scenario_file");  // a path on the recording's machine
  lo.metadata.erase("profiles_file");
  lo.metadata["mode"] = "replay";
  lo.metadata["replay_of"] = std::filesystem::path(o.path).filename().string();
  lo.metadata["replay_speed"] = o.speed;
  lo.name = "lunar-monitor replay";
  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  std::unique_ptr<live::LiveServer> server;
  try {
    server = std::make_unique<live::LiveServer>(lo, channels, [](const live::ClientPublication&) {
      return live::PublicationVerdict{false, "replay of a recorded run: there is no bench to command"};
    });
  } catch (const std::invalid_argument& e) {
    std::cerr << "lunar-monitor replay: --live-address: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lunar-monitor replay: " << e.what() << "\n";
    return kExitServiceFailed;
  }
  const std::string http = "http://" + o.address + ":" + std::to_string(server->port()) + "/";
  std::cout << "replay: " << server->url() << "  console " << http << "  " << msgs.size() << " messages, "
            << fmt::format("{:.3f} s of sim time at {}", seconds(msgs.back().log_ns - msgs.front().log_ns),
                           speed == 0.0 ? "full speed" : o.speed + "x")
            << std::endl;
  const auto stopped = [&] { return shutdown.requested(); };
  if (o.wait_for_client) {
    std::cout << "replay: waiting for a client" << std::endl;
    while (!stopped() && server->stats().clients_now == 0) {
      waker.wait_for(stopped, std::chrono::milliseconds(50));
    }
    // a second for the client to subscribe after its handshake
    waker.wait_for(stopped, std::chrono::seconds(1));
  }
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  const std::uint64_t t0 = msgs.front().log_ns;
  std::size_t i = 0;
  // when message k is due on the wall clock (at full speed: now)
  const auto due_at = [&](std::size_t k) {
    return wall0 + std::chrono::nanoseconds(
                       static_cast<std::int64_t>(speed > 0.0 ? static_cast<double>(msgs[k].log_ns - t0) / speed : 0.0));
  };
  std::uint64_t served_ns = t0;  // log time of the newest message served
  while (i < msgs.size() && !stopped()) {
    if (Clock::now() < due_at(i)) {
      waker.wait_for(stopped, due_at(i) - Clock::now());
      continue;
    }
    // everything due by now (at full speed: a batch of 4096), then the time
    const auto now = Clock::now();
    for (std::size_t n = 0; i < msgs.size() && n < 4096 && due_at(i) <= now; ++i, ++n) {
      server->publish(msgs[i].channel, msgs[i].log_ns, arena.data() + msgs[i].at, msgs[i].size);
      served_ns = msgs[i].log_ns;
    }
    server->set_time(served_ns);
  }
  // (interrupted before the first message, nothing was served: served_ns is t0)
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  server->broadcast_status(live::StatusLevel::kInfo, fmt::format("replay finished: {} of {} messages", i, msgs.size()));
  std::cout << fmt::format("replay: {} of {} messages in {:.3f} s wall ({:.1f}x)", i, msgs.size(), wall_s,
                           wall_s > 0 ? seconds(served_ns - t0) / wall_s : 0.0)
            << std::endl;
  if (!o.exit_at_end) {
    std::cout << "replay: serving until interrupted (Ctrl-C)" << std::endl;
    while (!stopped()) {
      waker.wait_for(stopped, std::chrono::milliseconds(200));
    }
  }
  server->stop();
  const live::LiveStats st = server->stats();
  std::cout << fmt::format("replay: sent {} messages to {} clients, {} dropped for slow clients", st.messages_sent,
                           st.clients_connected, st.messages_dropped)
            << std::endl;
  return r.error ? kExitBadInput : kExitOk;
}

}  // namespace

bool is_mcap_tool(int argc, char** argv) {
  if (argc < 2) {
    return false;
  }
  const std::string_view a = argv[1];
  return std::any_of(std::begin(kTools), std::end(kTools), [&](const char* t) { return a == t; });
}

int run_mcap_tool(int argc, char** argv) {
  CLI::App app("lunar-monitor: a recording's contents, a topic as CSV, or a replay through the live stream");
  app.require_subcommand(1);
  std::string path;
  bool json = false;
  auto* info = app.add_subcommand("info", "channels, counts, time range, gaps and chunks of a recording");
  info->add_option("file", path, "the recording (RUN.mcap)")->required();
  info->add_flag("--json", json, "machine-readable");
  std::string topic, csv;
  auto* exp = app.add_subcommand("export", "one topic's messages as CSV, a column per field");
  exp->add_option("file", path, "the recording (RUN.mcap)")->required();
  exp->add_option("--topic", topic, "the topic (e.g. lunar/TruthState)")->required();
  exp->add_option("--csv", csv, "the CSV file to write ('-': standard output)")->required();
  ReplayOptions ro;
  auto* rep = app.add_subcommand("replay", "serve a recording through the live stream (Foxglove WebSocket + console)");
  rep->add_option("file", ro.path, "the recording (RUN.mcap)")->required();
  rep->add_option("--speed", ro.speed, "sim seconds per wall second, in [0.1, 100], or 'max' (default 1)");
  rep->add_option("--live-port", ro.port, "the stream's port (0: a free one; default 8765)")
      ->check(CLI::Range(0, 65535));
  rep->add_option("--live-address", ro.address, "a loopback address (default 127.0.0.1)");
  rep->add_option("--console-dir", ro.console_dir, "the console's files")->check(CLI::ExistingDirectory);
  rep->add_flag_callback(
      "--no-wait", [&ro] { ro.wait_for_client = false; }, "start at once, not at the first client");
  rep->add_flag("--exit-at-end", ro.exit_at_end, "exit once the recording is served (default: serve until Ctrl-C)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (info->parsed()) {
      return run_info(path, json);
    }
    if (exp->parsed()) {
      return run_export(path, topic, csv);
    }
    return run_replay(ro);
  } catch (const std::exception& e) {
    std::cerr << "lunar-monitor: " << e.what() << "\n";
    return kExitServiceFailed;
  }
}

}  // namespace lunar::monitor
