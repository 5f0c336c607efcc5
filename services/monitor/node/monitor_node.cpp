#include "node/monitor_node.hpp"

#include <fastrtps/config.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <idl_schemas.hpp>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "lunar/common/errors.hpp"
#include "lunar/common/mcap_writer.hpp"
#include "lunar/common/moon.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/common/segment_files.hpp"
#include "lunar/common/trajectory_recorder.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/live/live_server.hpp"
#include "lunar/monitor/monitor_core.hpp"
#include "lunar/monitor/reference.hpp"

namespace lunar::monitor {
namespace {

using namespace std::chrono_literals;

/// The live stream's view of the recorded topics: each channel registers itself as it is made;
/// the server exists once all are (and not at all with --no-live).
struct LiveTap {
  std::vector<live::LiveChannel> channels;
  live::LiveServer* server = nullptr;
  std::uint64_t sim_time_ns = 0;  ///< the newest sim time of a data sample (the stream's time)
};

/// One recorded topic: its reader, MCAP channel, and whether it counts in the run digest.
struct Channel {
  virtual ~Channel() = default;
  virtual std::size_t drain(McapWriter& mcap, StreamTracker& tracker) = 0;
  virtual int matched() const = 0;
};

/// The schema of one of the bench's IDL texts (a parse error is the build's, not the run's).
omgidl::Schema parsed_schema(const std::string& text) {
  std::string error;
  std::optional<omgidl::Schema> s = omgidl::Schema::parse(text, &error);
  if (!s) {
    throw std::logic_error("the bench's own IDL does not parse: " + error);
  }
  return *s;
}

/// Log time is sim time; publish time is the wall time the sample was received.
template <class T>
struct TypedChannel : Channel {
  TypedChannel(dds::Participant& p, const std::string& profile, dds::Waker* w, McapWriter& mcap, const char* idl_text,
               bool digest, LiveTap& live_tap)
      : reader(p, profile, w),
        in_digest(digest),
        tap(live_tap),
        schema(std::string(msg::idl::k_common) + idl_text),
        finite_check(parsed_schema(schema), dds::TopicTraits<T>::kTypeName) {
    reader.stamp_receipts();
    const auto sid = mcap.add_schema(dds::TopicTraits<T>::kTypeName, "omgidl", schema);
    channel_id = mcap.add_channel(sid, dds::TopicTraits<T>::kName, "cdr");
    live_id = static_cast<std::uint32_t>(tap.channels.size() + 1);
    tap.channels.push_back(
        {live_id, dds::TopicTraits<T>::kName, "cdr", dds::TopicTraits<T>::kTypeName, schema, "omgidl"});
  }
  std::size_t drain(McapWriter& mcap, StreamTracker& tracker) override {
    batch.clear();
    receipts.clear();
    sources.clear();
    reader.take_all(batch, &receipts, &sources);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const T& s = batch[i];
      const std::vector<std::uint8_t> bytes = dds::serialize(s);
      const auto t = static_cast<std::uint64_t>(std::max<std::int64_t>(0, s.header().sim_time_ns()));
      const auto rx = static_cast<std::uint64_t>(std::max<std::int64_t>(0, i < receipts.size() ? receipts[i] : 0));
      mcap.write_message(channel_id, s.header().seq(), t, rx, bytes.data(), bytes.size());
      if (tap.server != nullptr) {
        tap.server->publish(live_id, t, bytes.data(), bytes.size());
        if (on_live) {
          on_live(s, i < sources.size() ? sources[i] : 0, static_cast<std::int64_t>(rx));
        }
      }
      std::string what;
      const NonFiniteCheck::Result checked = finite_check.check(bytes, &what);
      if (checked != NonFiniteCheck::Result::kFinite && ++flagged <= kFlaggedLogged) {
        spdlog::warn("{} seq {} from {}: {}: recorded, {}{}", dds::TopicTraits<T>::kName, s.header().seq(),
                     s.header().source().to_string(), what,
                     checked == NonFiniteCheck::Result::kNonFinite
                         ? (in_digest ? "counted as non-finite" : "not a data stream: not counted")
                         : "does not decode with its own schema: not checked",
                     flagged == kFlaggedLogged ? " (the next ones of this topic are not logged)" : "");
      }
      if (in_digest) {
        tap.sim_time_ns = std::max(tap.sim_time_ns, t);
        tracker.add(dds::TopicTraits<T>::kName, s.header().source().to_string(), s.header().seq(),
                    s.header().sim_time_ns(), bytes.data(), bytes.size(),
                    checked != NonFiniteCheck::Result::kNonFinite);
      }
      if (observe) {
        observe(s);
      }
    }
    return batch.size();
  }
  int matched() const override { return reader.matched(); }

  dds::Reader<T> reader;
  std::vector<T> batch;
  std::vector<std::int64_t> receipts;
  std::vector<std::int64_t> sources;
  std::uint16_t channel_id = 0;
  bool in_digest;
  LiveTap& tap;
  const std::string schema;     ///< the IDL text of T with the common types (MCAP, live stream, check)
  NonFiniteCheck finite_check;  ///< NaN and infinity: counted by the tracker (data streams), logged
  std::uint64_t flagged = 0;    ///< samples of this topic with a NaN or an infinity, or that do not decode
  static constexpr std::uint64_t kFlaggedLogged = 5;  ///< per topic; the rest are not logged
  std::uint32_t live_id = 0;
  std::function<void(const T&)> observe;  ///< called for every sample after it is recorded
  /// Called for every sample after it went to the live stream: its writer's wall time of writing
  /// and the monitor's of receipt [ns since the UNIX epoch].
  std::function<void(const T&, std::int64_t source_ns, std::int64_t receipt_ns)> on_live;
};

/// A channel of the monitor's own, in JSON (schema encoding jsonschema): recorded (record()) or
/// for the live stream only (live()).
struct JsonChannel {
  JsonChannel(McapWriter& mcap, LiveTap& live_tap, const char* topic, const char* schema_name, const char* schema,
              bool recorded)
      : tap(live_tap) {
    if (recorded) {
      channel_id = mcap.add_channel(mcap.add_schema(schema_name, "jsonschema", schema), topic, "json");
    }
    live_id = static_cast<std::uint32_t>(tap.channels.size() + 1);
    tap.channels.push_back({live_id, topic, "json", schema_name, schema, "jsonschema"});
  }
  void record(McapWriter& mcap, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, const std::string& text) {
    mcap.write_message(channel_id, ++seq, log_time_ns, publish_time_ns,
                       reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    live(log_time_ns, text);
  }
  void live(std::uint64_t log_time_ns, const std::string& text) const {
    if (tap.server != nullptr) {
      tap.server->publish(live_id, log_time_ns, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    }
  }
  LiveTap& tap;
  std::uint16_t channel_id = 0;
  std::uint32_t live_id = 0;
  std::uint32_t seq = 0;
};

/// The stream's latency probe (live only): now and then, a TruthState's wall times of writing (by
/// the plant) and of receipt (by the monitor), sent right after it; the console times its own
/// arrival of that sample against them.
inline constexpr const char* kProbeTopic = "lunar/monitor/StreamProbe";
inline constexpr const char* kProbeSchemaName = "lunar.monitor.StreamProbe";
inline constexpr const char* kProbeSchema = R"({
  "title": "lunar.monitor.StreamProbe",
  "description": "Wall times of one TruthState on its way to the clients: written by the plant, received and sent on by the monitor",
  "type": "object",
  "properties": {
    "topic": {"type": "string"},
    "seq": {"type": "integer"},
    "sim_time_ns": {"type": "integer"},
    "source_wall_ns": {"type": "integer", "description": "the plant's DDS source timestamp, ns since the UNIX epoch"},
    "receipt_wall_ns": {"type": "integer", "description": "the monitor's DDS reception timestamp"},
    "sent_wall_ns": {"type": "integer", "description": "when the monitor handed the sample to the stream"}
  },
  "required": ["topic", "seq", "sim_time_ns", "source_wall_ns", "receipt_wall_ns", "sent_wall_ns"]
})";
/// One TruthState in this many is probed (by header.seq: whatever its place in a drained batch).
inline constexpr std::uint32_t kProbeEverySeq = 64;

/// The scenario file's bytes, for the recording's attachment ("" when unreadable).
std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::uint64_t unix_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

/// A fresh operator token: 128 random bits in hex.
std::string live_token() {
  std::random_device rd;
  std::string t;
  for (int i = 0; i < 4; ++i) {
    t += fmt::format("{:08x}", rd());
  }
  return t;
}

/// OUT/live.json: where the stream is and the operator token, created readable by its owner
/// only (never for an instant by others); throws naming the file when it cannot be written.
void write_live_file(const std::filesystem::path& path, const std::string& url, const std::string& http,
                     const std::string& token) {
  ::unlink(path.c_str());  // an older file keeps its mode: start from none
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  const std::string text = nlohmann::json{{"url", url}, {"console", http}, {"token", token}}.dump(2) + "\n";
  const bool ok = fd >= 0 && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const int err = errno;
  if (fd >= 0) {
    ::close(fd);
  }
  if (!ok) {
    throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(err));
  }
}

/// What the console needs of the run besides the stream: the Moon, the site, the limits.
std::map<std::string, std::string> live_metadata(const Scenario& sc, const dds::ServiceOptions& opts) {
  const auto num = [](double v) { return fmt::format("{}", v); };
  std::map<std::string, std::string> m = {
      {"scenario", sc.name},
      {"run_id", std::to_string(opts.run_id)},
      {"mode", opts.realtime ? "realtime" : "lockstep"},
      {"lunar_version", LUNAR_VERSION},
      {"moon_radius_m", num(sc.moon.radius_m)},
      {"moon_rotation_radps", num(sc.moon.rotation ? sc.moon.rotation_rate_radps : 0.0)},
      {"site_lat_deg", num(sc.site.lat_deg)},
      {"site_lon_deg", num(sc.site.lon_deg)},
      {"crash_vertical_speed_mps", num(sc.crash.vertical_speed_mps)},
      {"crash_horizontal_speed_mps", num(sc.crash.horizontal_speed_mps)},
      {"crash_tilt_deg", num(sc.crash.tilt_deg)}};
  const auto limit = [&](const char* key, const std::optional<double>& v) {
    if (v) {
      m[key] = num(*v);
    }
  };
  limit("limit_vertical_speed_mps", sc.limits.vertical_speed_mps);
  limit("limit_horizontal_speed_mps", sc.limits.horizontal_speed_mps);
  limit("limit_tilt_deg", sc.limits.tilt_deg);
  limit("limit_miss_distance_m", sc.limits.miss_distance_m);
  return m;
}

msg::BenchCommand to_msg(live::OperatorRequest::Command c) {
  switch (c) {
    case live::OperatorRequest::Command::kArm:
      return msg::CMD_ARM;
    case live::OperatorRequest::Command::kDescend:
      return msg::CMD_DESCEND;
    case live::OperatorRequest::Command::kAbort:
      return msg::CMD_ABORT;
    case live::OperatorRequest::Command::kRetarget:
      return msg::CMD_RETARGET;
  }
  return msg::CMD_ABORT;
}

}  // namespace

std::filesystem::path installed_console_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path dir = exe.parent_path().parent_path() / "console";
  return !ec && std::filesystem::exists(dir / "index.html", ec) ? dir : std::filesystem::path();
}

int run_monitor_node(const dds::ServiceOptions& opts) {
  const lunar::Scenario sc = lunar::load_scenario(opts.scenario_file);
  const std::filesystem::path out_dir =
      opts.out_dir.empty() ? std::filesystem::path(".") : std::filesystem::path(opts.out_dir);
  std::filesystem::create_directories(out_dir);

  // A restart's segment N: recording-N.mcap, digest-N.json, trajectory-N.csv beside the first's.
  const std::filesystem::path recording_file = out_dir / segment_file("recording", "mcap", opts.segment);
  const std::filesystem::path digest_file = out_dir / segment_file("digest", "json", opts.segment);
  const std::filesystem::path trajectory_file = out_dir / segment_file("trajectory", "csv", opts.segment);
  if (opts.segment > 0) {
    spdlog::warn("restarted mid-run: recording segment {} into {}", opts.segment, recording_file.string());
  }
  McapWriter mcap;
  McapWriterOptions mo;
  mo.library = std::string("lunar-monitor ") + LUNAR_VERSION;
  if (!mcap.open(recording_file.string(), mo)) {
    // A file that cannot be created is a bad --out (exit 2); one that cannot be written, a
    // failure of the run (exit 3).
    if (!mcap.is_open()) {
      throw ConfigError(mcap.error());
    }
    throw std::runtime_error(mcap.error());
  }
  // What the run was: a Metadata record (with what the console needs of the run besides the
  // stream, for a replay: the Moon, the site, the limits), and the scenario file as an attachment.
  std::map<std::string, std::string> run_metadata = live_metadata(sc, opts);
  run_metadata.insert({{"scenario_file", opts.scenario_file},
                       {"domain_id", std::to_string(dds::resolve_domain_id(opts.domain_id))},
                       {"fastdds_version", FASTRTPS_VERSION_STR},
                       {"profiles_file", opts.profiles_file},
                       {"segment", std::to_string(opts.segment)}});
  mcap.add_metadata("lunar_run", run_metadata);
  mcap.add_attachment(std::filesystem::path(opts.scenario_file).filename().string(), "application/yaml", 0, unix_ns(),
                      file_text(opts.scenario_file));
  StreamTracker tracker(opts.segment > 0);
  Liveness liveness(2'000'000'000);
  // The flown trajectory in the paper's variables (OUT/trajectory.csv), from every truth sample.
  TrajectoryRecorder trajectory{MoonModel(sc.moon)};

  LiveTap tap;
  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.domain_id), opts.profiles_file,
                                dds::participant_profile(opts, "lunar_monitor_participant"), "monitor",
                                opts.participant_id >= 0 ? opts.participant_id
                                : opts.segment > 0       ? dds::kRestartParticipantIdBase + opts.segment
                                                         : -1,
                                opts.security_dir});
  // Reliable in both modes: in real time the writers are reliable (KEEP_LAST) for the recorder's
  // sake while the control loop reads best effort (deploy/profiles/lunar.xml).
  const std::string rprof = "lunar_record_reader";
  // The readers wake no one: the monitor drains them every 50 ms, off the lockstep's critical
  // path (a wake-up per sample cost the bench one context switch per sample).
  std::vector<std::unique_ptr<Channel>> data;  // the streams of the run digest
  data.push_back(
      std::make_unique<TypedChannel<msg::SimClock>>(participant, rprof, nullptr, mcap, msg::idl::k_clock, true, tap));
  auto truth =
      std::make_unique<TypedChannel<msg::TruthState>>(participant, rprof, nullptr, mcap, msg::idl::k_truth, true, tap);
  truth->observe = [&trajectory](const msg::TruthState& s) {
    trajectory.add(s.header().sim_time_ns(), vec_from_array(s.r_I_m()), vec_from_array(s.v_I_mps()));
  };
  TypedChannel<msg::TruthState>& truth_channel = *truth;
  data.push_back(std::move(truth));
  data.push_back(std::make_unique<TypedChannel<msg::ImuSample>>(participant, rprof, nullptr, mcap, msg::idl::k_sensors,
                                                                true, tap));
  data.push_back(std::make_unique<TypedChannel<msg::AltimeterSample>>(participant, rprof, nullptr, mcap,
                                                                      msg::idl::k_sensors, true, tap));
  data.push_back(std::make_unique<TypedChannel<msg::VelocimeterSample>>(participant, rprof, nullptr, mcap,
                                                                        msg::idl::k_sensors, true, tap));
  data.push_back(std::make_unique<TypedChannel<msg::ThrustCommand>>(participant, rprof, nullptr, mcap,
                                                                    msg::idl::k_guidance, true, tap));
  auto nav =
      std::make_unique<TypedChannel<msg::NavState>>(participant, rprof, nullptr, mcap, msg::idl::k_guidance, true, tap);
  TypedChannel<msg::NavState>& nav_channel = *nav;
  data.push_back(std::move(nav));
  auto status = std::make_unique<TypedChannel<msg::GuidanceStatus>>(participant, rprof, nullptr, mcap,
                                                                    msg::idl::k_guidance, true, tap);
  TypedChannel<msg::GuidanceStatus>& status_channel = *status;
  data.push_back(std::move(status));
  data.push_back(std::make_unique<TypedChannel<msg::TouchdownReport>>(participant, "lunar_control_reader", nullptr,
                                                                      mcap, msg::idl::k_bench, true, tap));
  // Control and heartbeats are recorded but carry run ids and wall time: not in the digest.
  TypedChannel<msg::BenchControl> control(participant, "lunar_control_reader", nullptr, mcap, msg::idl::k_bench, false,
                                          tap);
  TypedChannel<msg::HandoverState> handover(participant, "lunar_control_reader", nullptr, mcap, msg::idl::k_handover,
                                            false, tap);
  TypedChannel<msg::Heartbeat> heartbeats(participant, "lunar_heartbeat_reader", nullptr, mcap, msg::idl::k_bench,
                                          false, tap);
  // The CAN bridge's statistics (only when a board flies on CAN): recorded, not in the digest
  // (they carry wall-clock rates and latencies).
  TypedChannel<msg::CanBridgeStats> can_stats(participant, "lunar_realtime_reader", nullptr, mcap, msg::idl::k_hil,
                                              false, tap);
  // The monitor's own channels: the reference trajectory (recorded, so a replay shows it) and the
  // stream's latency probe (live only: wall times mean nothing in a replay).
  JsonChannel reference_channel(mcap, tap, kReferenceTopic, kReferenceSchemaName, kReferenceSchema, true);
  JsonChannel probe_channel(mcap, tap, kProbeTopic, kProbeSchemaName, kProbeSchema, false);
  dds::HeartbeatPublisher heartbeat(participant, "monitor", &waker);

  // The live stream: every recorded topic to Foxglove WebSocket clients, and operator commands
  // from them (with the token printed at start) out on BenchControl.
  std::mutex commands_mu;
  std::vector<live::OperatorRequest> commands;  // accepted on the server's thread, sent from this one
  std::unique_ptr<live::LiveServer> live_server;
  std::atomic<bool> taking_commands{true};  // until the run's loop ends: later ones would never go out
  std::unique_ptr<dds::Writer<msg::BenchControl>> command_w;
  const std::string token = opts.live_port >= 0 ? live_token() : "";
  if (opts.live_port >= 0) {
    command_w = std::make_unique<dds::Writer<msg::BenchControl>>(participant, "lunar_control_writer", nullptr);
    live::LiveServerOptions lo;
    lo.address = opts.live_address;
    lo.port = static_cast<std::uint16_t>(opts.live_port);
    lo.static_dir = opts.console_dir.empty() ? installed_console_dir() : std::filesystem::path(opts.console_dir);
    lo.metadata = live_metadata(sc, opts);
    const auto on_publication = [&](const live::ClientPublication& p) -> live::PublicationVerdict {
      if (p.topic != live::kCommandTopic) {
        return {false, "topic '" + p.topic + "': operator commands go on " + live::kCommandTopic};
      }
      if (p.encoding != "json") {
        return {false, "encoding '" + p.encoding + "': " + live::kCommandTopic + " takes json"};
      }
      std::string error;
      const std::optional<live::OperatorRequest> r = live::parse_operator_request(p.payload, token, error);
      if (!r) {
        return {false, error};
      }
      if (!taking_commands.load()) {
        return {false, "the run is ending: no more commands go out"};
      }
      const std::scoped_lock lock(commands_mu);
      if (commands.size() >= 64) {
        return {false, "64 commands are waiting to be sent already"};
      }
      commands.push_back(*r);
      return {true, std::string(live::command_name(r->command)) + " queued for the flight computer"};
    };
    try {
      live_server = std::make_unique<live::LiveServer>(lo, tap.channels, on_publication);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("--live-address: ") + e.what());
    }
    tap.server = live_server.get();
    const std::string where = opts.live_address + ":" + std::to_string(live_server->port());
    // The token goes to OUT/live.json (its owner only) and the bench's terminal, not the log.
    spdlog::info("live: {} (console http://{}/ {}), operator token in {}", live_server->url(), where,
                 lo.static_dir.empty() ? "not built" : "from " + lo.static_dir.string(),
                 (out_dir / "live.json").string());
    write_live_file(out_dir / "live.json", live_server->url(), "http://" + where + "/", token);
  }
  std::uint32_t command_seq = 0;
  const auto send_operator_commands = [&] {
    std::vector<live::OperatorRequest> batch;
    {
      const std::scoped_lock lock(commands_mu);
      batch.swap(commands);
    }
    for (const auto& r : batch) {
      msg::BenchControl m;
      m.header().source("monitor");
      m.header().seq(++command_seq);
      // Due now: guidance executes it at its first cycle after it arrives.
      m.header().sim_time_ns(static_cast<std::int64_t>(tap.sim_time_ns));
      m.command(to_msg(r.command));
      m.lat_deg(r.lat_deg);
      m.lon_deg(r.lon_deg);
      m.run_id(opts.run_id);
      const bool ok = command_w->write(m);
      spdlog::info("operator command {} from the live stream {} at t = {:.3f} s", live::command_name(r.command),
                   ok ? "sent" : "NOT sent (DDS refused it)", static_cast<double>(tap.sim_time_ns) * 1e-9);
      if (!ok) {
        live_server->broadcast_status(
            live::StatusLevel::kError,
            std::string("operator command ") + live::command_name(r.command) + " could not be sent on DDS");
      }
    }
  };
  // The latency probe: one TruthState in kProbeEverySeq, right after it went to the stream.
  truth_channel.on_live = [&](const msg::TruthState& s, std::int64_t source_ns, std::int64_t receipt_ns) {
    if (s.header().seq() % kProbeEverySeq != 0) {
      return;
    }
    const nlohmann::json j = {{"topic", dds::TopicTraits<msg::TruthState>::kName},
                              {"seq", s.header().seq()},
                              {"sim_time_ns", s.header().sim_time_ns()},
                              {"source_wall_ns", source_ns},
                              {"receipt_wall_ns", receipt_ns},
                              {"sent_wall_ns", unix_ns()}};
    probe_channel.live(static_cast<std::uint64_t>(std::max<std::int64_t>(0, s.header().sim_time_ns())), j.dump());
  };

  // The reference trajectory: the gravity turn from the navigated state where guidance enters
  // BRAKING (and again after a retarget in it), at the thrust/mass guidance commands there.
  const MoonModel moon(sc.moon);
  std::map<std::int64_t, std::pair<Vec3, Vec3>> nav_by_t;  // the last NavStates, by sim time
  nav_channel.observe = [&](const msg::NavState& n) {
    if (n.initialised()) {
      nav_by_t[n.header().sim_time_ns()] = {vec_from_array(n.r_I_m()), vec_from_array(n.v_I_mps())};
      if (nav_by_t.size() > 256) {
        nav_by_t.erase(nav_by_t.begin());
      }
    }
  };
  std::string reference_text;  // the newest, sent again every second for clients that came later
  std::uint64_t reference_log_ns = 0;
  std::string reference_reason;  // set while a reference is due
  int reference_attempts = 0;
  std::optional<msg::GuidancePhase> last_phase;
  double reference_site_lat = 0.0;
  double reference_site_lon = 0.0;
  const auto plan_reference = [&](const msg::GuidanceStatus& st) {
    const std::int64_t t = st.header().sim_time_ns();
    auto it = nav_by_t.upper_bound(t);  // the newest NavState at or before the status
    if (it == nav_by_t.begin()) {
      return;  // none yet: the next cycle
    }
    --it;
    const ReferenceStart start{t, it->second.first, it->second.second, st.thrust_to_mass_mps2()};
    const ReferenceTrajectory ref = solve_reference(moon, start);
    // The first cycles of the phase may not command the turn's thrust yet: a few more tries.
    if (!ref.ok && ++reference_attempts < 20) {
      return;
    }
    reference_text = reference_json(ref, reference_reason);
    reference_log_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, t));
    reference_channel.record(mcap, reference_log_ns, unix_ns(), reference_text);
    if (ref.ok) {
      spdlog::info(
          "reference trajectory ({}): gravity turn at N = {:.3f} m/s^2 from {:.0f} m, {:.1f} m/s, alpha "
          "{:.2f} deg: {} points over {:.1f} s",
          reference_reason, start.N_mps2, ref.y0_m, ref.u0_mps, ref.alpha0_deg, ref.points.size(),
          ref.points.back().t_s);
    } else {
      spdlog::warn("no reference trajectory ({}): {}", reference_reason, ref.error);
    }
    reference_reason.clear();
  };

  // What guidance refused, said to every client (the console shows it).
  std::uint32_t rejected_commands = 0;
  // What guidance went through, for the run's verdict beyond the touchdown (a campaign's "no
  // safe-mode entry"): every GuidanceStatus is seen here, not only the bench's 10 Hz copy.
  std::uint64_t safe_mode_entries = 0;
  bool in_safe_mode = false;
  std::vector<std::pair<std::int64_t, int>> phases_seen;  // (sim time, phase) at each change
  status_channel.observe = [&](const msg::GuidanceStatus& st) {
    if (st.safe_mode() && !in_safe_mode) {
      ++safe_mode_entries;
    }
    in_safe_mode = st.safe_mode();
    if (phases_seen.empty() || phases_seen.back().second != static_cast<int>(st.phase())) {
      phases_seen.emplace_back(st.header().sim_time_ns(), static_cast<int>(st.phase()));
    }
    if (st.phase() == msg::PHASE_BRAKING) {
      const double t_s = static_cast<double>(st.header().sim_time_ns()) * 1e-9;
      if (last_phase != msg::PHASE_BRAKING) {
        reference_reason = fmt::format("BRAKING entry at t = {:.2f} s", t_s);
      } else if (st.site_lat_deg() != reference_site_lat || st.site_lon_deg() != reference_site_lon) {
        reference_reason =
            fmt::format("retarget to ({:.4f}, {:.4f}) deg at t = {:.2f} s", st.site_lat_deg(), st.site_lon_deg(), t_s);
      }
      if (last_phase != msg::PHASE_BRAKING || st.site_lat_deg() != reference_site_lat ||
          st.site_lon_deg() != reference_site_lon) {
        reference_attempts = 0;
        reference_site_lat = st.site_lat_deg();
        reference_site_lon = st.site_lon_deg();
      }
      if (!reference_reason.empty()) {
        plan_reference(st);
      }
    }
    last_phase = st.phase();
    if (st.rejected_commands() > rejected_commands && live_server) {
      live_server->broadcast_status(live::StatusLevel::kError,
                                    "guidance refused an operator command at t = " +
                                        std::to_string(static_cast<double>(st.header().sim_time_ns()) * 1e-9) +
                                        " s (phase " + std::to_string(static_cast<int>(st.phase())) + ", " +
                                        std::to_string(st.rejected_commands()) +
                                        " refused in all): not possible in this phase, or the site is out of reach");
    }
    rejected_commands = std::max(rejected_commands, st.rejected_commands());
  };

  bool stop = false;
  control.observe = [&](const msg::BenchControl& c) {
    if ((opts.run_id == 0 || c.run_id() == opts.run_id) && c.command() == msg::CMD_STOP) {
      stop = true;
    }
  };
  std::uint64_t stale_events = 0;
  std::vector<std::string> stale_reported;
  const auto wall_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
  heartbeats.observe = [&](const msg::Heartbeat& h) {
    liveness.heard(h.process().to_string(), wall_ns());
    if (h.state() == msg::PROC_FAILED) {
      spdlog::error("process {} reports failure: {}", h.process(), h.info());
    }
  };
  const auto drain_all = [&] {
    std::size_t n = 0;
    for (auto& c : data) {
      n += c->drain(mcap, tracker);
    }
    n += control.drain(mcap, tracker);
    n += handover.drain(mcap, tracker);
    n += heartbeats.drain(mcap, tracker);
    n += can_stats.drain(mcap, tracker);
    return n;
  };

  // A write error of the recording fails the run: the monitor says so at once (its heartbeat,
  // which ends the bench's run) and exits 3, but goes on taking samples so no writer blocks.
  bool recording_failed = false;
  const auto check_recording = [&] {
    if (!mcap.ok() && !recording_failed) {
      recording_failed = true;
      spdlog::error("recording failed: {}", mcap.error());
      heartbeat.set_state(msg::PROC_FAILED, "recording failed: " + mcap.error());
    }
  };
  std::int64_t last_flush = wall_ns();
  std::int64_t last_reference_live = wall_ns();
  while (!shutdown.requested() && !stop) {
    waker.wait_for([&] { return shutdown.requested(); }, 50ms);
    drain_all();
    check_recording();
    if (live_server) {
      live_server->set_time(tap.sim_time_ns);
      send_operator_commands();
      if (!reference_text.empty() && wall_ns() - last_reference_live > 1'000'000'000) {
        reference_channel.live(reference_log_ns, reference_text);
        last_reference_live = wall_ns();
      }
    }
    std::string m;
    for (const auto& c : data) {
      if (c->matched() < 1) {
        m = " every data writer";
      }
    }
    if (control.matched() < 1) m += " BenchControl writer (bench)";
    if (handover.matched() < 1) m += " HandoverState writer (bench)";
    if (heartbeat.state() != msg::PROC_RUNNING && !recording_failed) {
      heartbeat.set_state(m.empty() ? msg::PROC_READY : msg::PROC_STARTING, m.empty() ? "" : "waiting for" + m);
      if (tracker.total_samples() > 0) heartbeat.set_state(msg::PROC_RUNNING);
    }
    heartbeat.tick(tracker.total_samples(), 0, tracker.total_gaps(), 0);
    for (const auto& name : liveness.stale(wall_ns())) {
      if (std::find(stale_reported.begin(), stale_reported.end(), name) == stale_reported.end()) {
        spdlog::warn("no heartbeat from {} for more than 2 s", name);
        stale_reported.push_back(name);
        ++stale_events;
      }
    }
    // At least one chunk a second, complete in the file (a full chunk is written at once).
    if (wall_ns() - last_flush > 1'000'000'000) {
      mcap.flush();
      check_recording();
      last_flush = wall_ns();
    }
  }
  taking_commands = false;
  if (live_server) {
    send_operator_commands();  // what was accepted before the loop ended still goes out
  }
  // End of run: the data writers flush (wait for our acknowledgements) and then leave; record
  // until every one of them is gone so nothing in flight is lost.
  if (!recording_failed) {
    heartbeat.set_state(msg::PROC_STOPPING);
  }
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (std::chrono::steady_clock::now() < deadline) {
    drain_all();
    bool any = false;
    for (const auto& c : data) {
      any = any || c->matched() > 0;
    }
    if (!any) {
      break;
    }
    waker.wait_for([] { return false; }, 20ms);
  }
  drain_all();
  // What the recorder saw of every writer's sequence (header.seq): a Metadata record, indexed in
  // the summary, so the file says itself whether a sample is missing ("lunar-monitor info").
  {
    std::map<std::string, std::string> streams = {{"gaps_total", std::to_string(tracker.total_gaps())},
                                                  {"samples_total", std::to_string(tracker.total_samples())}};
    for (const auto& [key, s] : tracker.streams()) {
      streams[key] = fmt::format("samples={} gaps={} out_of_order={} first_seq={} before_first={}", s.samples, s.gaps,
                                 s.out_of_order, s.first_seq, s.before_first);
    }
    mcap.add_metadata("lunar_streams", streams);
  }
  mcap.close();
  check_recording();
  live::LiveStats live_stats;
  if (live_server) {
    live_server->set_time(tap.sim_time_ns);
    live_server->stop();  // each client gets what is queued for it, then the close (1 s at most)
    live_stats = live_server->stats();
    tap.server = nullptr;
    live_server.reset();
  }

  nlohmann::json j;
  j["digest"] = tracker.combined_digest();
  j["samples"] = tracker.total_samples();
  j["gaps"] = tracker.total_gaps();
  j["segment"] = opts.segment;
  j["before_first"] = tracker.total_before_first();
  j["non_finite"] = tracker.total_non_finite();
  j["mode"] = opts.realtime ? "realtime" : "lockstep";
  j["stale_heartbeat_events"] = stale_events;
  {
    static constexpr const char* kPhaseNames[] = {"COAST",     "IGNITION_WAIT", "BRAKING", "TERMINAL",
                                                  "TOUCHDOWN", "ABORT",         "FAULT"};
    nlohmann::json phases = nlohmann::json::array();
    for (const auto& [t, ph] : phases_seen) {
      phases.push_back({{"sim_time_s", static_cast<double>(t) * 1e-9},
                        {"phase", ph >= 0 && ph < 7 ? kPhaseNames[ph] : std::to_string(ph)}});
    }
    j["guidance"] = {{"safe_mode_entries", safe_mode_entries}, {"phases", phases}};
  }
  j["recorded_messages"] = mcap.messages_written();
  j["recording"] = {{"chunks", mcap.stats().chunks},
                    {"uncompressed_bytes", mcap.stats().uncompressed_bytes},
                    {"compressed_bytes", mcap.stats().compressed_bytes},
                    {"file_bytes", mcap.stats().file_bytes},
                    {"error", mcap.error()}};
  j["live"] = {{"clients_connected", live_stats.clients_connected},
               {"messages_sent", live_stats.messages_sent},
               {"messages_dropped", live_stats.messages_dropped},
               {"bytes_sent", live_stats.bytes_sent},
               {"client_errors", live_stats.client_errors}};
  nlohmann::json streams = nlohmann::json::object();
  for (const auto& [key, s] : tracker.streams()) {
    streams[key] = {{"samples", s.samples},           {"gaps", s.gaps},
                    {"out_of_order", s.out_of_order}, {"first_seq", s.first_seq},
                    {"before_first", s.before_first}, {"last_sim_time_ns", s.last_sim_time_ns},
                    {"non_finite", s.non_finite},     {"digest", s.digest.hex()}};
  }
  j["streams"] = streams;
  std::ofstream(digest_file) << j.dump(2) << "\n";
  {
    std::ofstream csv(trajectory_file);
    trajectory.write_csv(csv);
    csv.flush();
    if (!csv) {
      spdlog::error("{}: cannot write", trajectory_file.string());
    }
  }
  spdlog::info("trajectory: {} rows from {} truth samples ({} ignored){}", trajectory.rows().size(),
               trajectory.samples(), trajectory.ignored(),
               trajectory.stopped() ? ", stopped below the stop speed" : "");
  spdlog::info("monitor stopped: {} samples in {} streams, {} gaps, {} non-finite, digest {}", tracker.total_samples(),
               tracker.streams().size(), tracker.total_gaps(), tracker.total_non_finite(), tracker.combined_digest());
  // Gaps are reported (digest.json, the log); the bench judges them: a fault in lockstep, a fact
  // of best-effort transport in real time.
  return recording_failed ? kExitServiceFailed : kExitOk;
}

}  // namespace lunar::monitor
