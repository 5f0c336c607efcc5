#include "lunar/bench/run.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include "lunar/bench/flight.hpp"
#include "lunar/bench/inprocess.hpp"
#include "lunar/bench/trajectory_check.hpp"
#include "lunar/common/applied.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/restart_ids.hpp"
#include "lunar/common/segment_files.hpp"
#include "lunar/common/time.hpp"

namespace lunar::bench {
namespace {

namespace fs = std::filesystem;

/// The readers of the bench's handover state: the monitor's recorder and the flight computer
/// (lunar-guidance, or lunar-can-bridge for a board).
constexpr int kHandoverReaders = 2;

/// The participants' lease (deploy/profiles/lunar.xml leaseDuration): how long the others keep a
/// killed participant's readers matched, and their reliable writers may block on them [s].
constexpr double kParticipantLeaseS = 10.0;

/// One process of a bench run.
struct Service {
  std::string name;   ///< lunar-NAME, and its heartbeat's process name
  bool dds = true;    ///< it has a heartbeat on DDS (the board emulator has none: it is a board)
  bool stops = true;  ///< it exits on STOP (the board emulator is stopped by SIGTERM)
};

/// The services of a bench run, in start order: the flight computer is lunar-guidance, or a
/// board on CAN behind lunar-can-bridge (and the board's emulator when asked for).
std::vector<Service> services_of(const RunOptions& opts) {
  std::vector<Service> s = {{"monitor"}, {"plant"}, {"imu"}};
  if (guidance_can_interface(opts).empty()) {
    s.push_back({"guidance"});
    return s;
  }
  if (opts.board_emu) {
    s.push_back({"board-emu", false, false});
  }
  s.push_back({"can-bridge"});
  return s;
}

/// Progress line: on a terminal rewritten in place, else one line every 5 s.
class Progress {
 public:
  Progress(bool enabled, Clock& clock) : enabled_(enabled), tty_(::isatty(STDOUT_FILENO) != 0), clock_(clock) {}
  void show(double sim_s, double alt_m, double speed_mps, const char* phase, double rtf) {
    if (!enabled_) {
      return;
    }
    const double now = clock_.now_s();
    if (now - last_s_ < (tty_ ? 0.2 : 5.0)) {
      return;
    }
    last_s_ = now;
    std::printf("%st = %8.2f s  altitude = %10.1f m  speed = %8.2f m/s  phase = %-13s  RTF = %6.1fx%s",
                tty_ ? "\r" : "", sim_s, alt_m, speed_mps, phase, rtf, tty_ ? "" : "\n");
    std::fflush(stdout);
  }
  void end() {
    if (enabled_ && tty_) {
      std::printf("\n");
    }
  }

 private:
  bool enabled_;
  bool tty_;
  Clock& clock_;
  double last_s_ = -std::numeric_limits<double>::infinity();  // the first line shows at once
};

ControlCommand control_command(OperatorCommandType c) {
  switch (c) {
    case OperatorCommandType::kArm:
      return ControlCommand::kArm;
    case OperatorCommandType::kDescend:
      return ControlCommand::kDescend;
    case OperatorCommandType::kAbort:
      return ControlCommand::kAbort;
    case OperatorCommandType::kRetarget:
      return ControlCommand::kRetarget;
  }
  return ControlCommand::kAbort;
}

/// How a phase of the run ended when it ended the run.
struct Ending {
  Verdict verdict = Verdict::kLanded;
  std::string message;
};

/// One supervised run, phase by phase: spawn, discovery, START, flight, STOP, judging.
class Supervisor {
 public:
  Supervisor(const RunOptions& opts, const Scenario& sc, const BenchSetup& setup, ProcessLauncher& launcher,
             BenchTransport& transport, Clock& clock, RunSummary& s)
      : opts_(opts),
        sc_(sc),
        setup_(setup),
        launcher_(launcher),
        transport_(transport),
        clock_(clock),
        s_(s),
        services_(services_of(opts)) {}

  int run() {
    t0_s_ = clock_.now_s();
    if (std::string error; !spawn_all(error)) {
      return finish({Verdict::kFailed, error});
    }
    if (const std::optional<Ending> e = wait_for_discovery()) {
      return finish(*e);
    }
    spdlog::info("all services ready after {:.2f} s; run id {}", clock_.now_s() - t0_s_, setup_.run_id);
    announce_live();
    if (!send_timeline_and_start()) {
      stop_services();
      return finish({Verdict::kFailed, "the handover state could not be sent"});
    }
    const Ending e = fly();
    stop_services();
    return finish(e);
  }

 private:
  std::string log_path(const std::string& name) const {
    return (fs::path(s_.out_dir) / "logs" / (name + ".log")).string();
  }

  /// Where the monitor's live stream is (OUT/live.json, written before it was ready), on stdout.
  void announce_live() const {
    if (opts_.live_port < 0) {
      return;
    }
    std::ifstream f(fs::path(s_.out_dir) / "live.json");
    std::ostringstream text;
    text << f.rdbuf();
    const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
    if (j.is_discarded() || !j.contains("url") || !j["url"].is_string()) {
      spdlog::warn("the monitor's live stream is not announced in {}", (fs::path(s_.out_dir) / "live.json").string());
      return;
    }
    const auto field = [&j](const char* key) { return j.value(key, std::string()); };
    std::printf("live: %s  console %s#token=%s  operator token %s\n", field("url").c_str(), field("console").c_str(),
                field("token").c_str(), field("token").c_str());
    std::fflush(stdout);
  }

  /// The command line of one service; a restarted one's with its own RTPS participant id
  /// (restart_participant_id > 0), and the sensor emulator's with --resume.
  std::vector<std::string> argv_of(const Service& sv, int restart_participant_id = -1) const {
    const std::string can = guidance_can_interface(opts_);
    std::vector<std::string> argv = {opts_.bin_dir + "/lunar-" + sv.name};
    if (sv.name == "board-emu") {
      // A board: its flight configuration and its bus, nothing of the bench.
      std::vector<std::string> board = {
          argv[0],         "--can",   opts_.board_can.empty() ? can : opts_.board_can,         "--flight",
          sc_.flight_file, "--stats", (fs::path(s_.out_dir) / "board-emu-stats.json").string()};
      if (opts_.can_fd) {
        board.push_back("--fd");
      }
      return board;
    }
    // The flight computer (and the bridge standing in for it, which needs the board's rates)
    // gets the flight configuration, never the scenario.
    const bool flight = sv.name == "guidance" || sv.name == "can-bridge";
    argv.insert(argv.end(), {flight ? "--flight" : "--scenario", flight ? sc_.flight_file : opts_.scenario_file,
                             "--domain", std::to_string(setup_.domain_id), "--profiles", setup_.profiles_file, "--out",
                             s_.out_dir, "--run-id", std::to_string(setup_.run_id)});
    if (sv.name == "can-bridge") {
      argv.insert(argv.end(), {"--can", can});
      if (opts_.can_fd) {
        argv.push_back("--fd");
      }
      argv.insert(argv.end(), opts_.bridge_args.begin(), opts_.bridge_args.end());
    }
    if (sv.name == "monitor") {
      if (monitor_segment_ > 0) {
        argv.insert(argv.end(), {"--segment", std::to_string(monitor_segment_)});
      }
      if (opts_.live_port < 0) {
        argv.push_back("--no-live");
      } else {
        argv.insert(argv.end(), {"--live-port", std::to_string(opts_.live_port)});
      }
    }
    if (restart_participant_id > 0) {
      argv.insert(argv.end(), {"--participant-id", std::to_string(restart_participant_id)});
      if (sv.name == "imu") {
        argv.push_back("--resume");
      }
    }
    if (sv.name == "plant" && opts_.lockstep_timeout_s > 0.0) {
      argv.insert(argv.end(), {"--lockstep-timeout-s", std::to_string(opts_.lockstep_timeout_s)});
    }
    if (opts_.realtime) {
      argv.push_back("--realtime");
    }
    if (sv.dds && !setup_.security_dir.empty()) {
      argv.insert(argv.end(), {"--secure", setup_.security_dir});
    }
    if (sv.dds && !setup_.hosts.dds_profile.empty()) {
      argv.insert(argv.end(), {"--dds-profile", setup_.hosts.dds_profile});
    }
    // On another host: the command that runs it there ([ip, netns, exec, NS]) first.
    std::vector<std::string> prefix = setup_.hosts.prefix_of(sv.name);
    prefix.insert(prefix.end(), argv.begin(), argv.end());
    return prefix;
  }

  /// Starts every service as its own process; false with error when one cannot start. What an
  /// earlier run left in OUT that a killed monitor would not overwrite (digests, trajectories,
  /// later segments) goes first, so that nothing of it is read as this run's.
  bool spawn_all(std::string& error) {
    std::error_code old_ec;
    for (const auto& entry : fs::directory_iterator(s_.out_dir, old_ec)) {
      const std::string f = entry.path().filename().string();
      const bool stale = f == "digest.json" || f == "trajectory.csv" || f.rfind("digest-", 0) == 0 ||
                         f.rfind("trajectory-", 0) == 0 || f.rfind("recording-", 0) == 0;
      if (stale && entry.is_regular_file(old_ec)) {
        fs::remove(entry.path(), old_ec);
      }
    }
    for (const auto& sv : services_) {
      const std::string log = log_path(sv.name);
      std::error_code ec;
      fs::remove(log, ec);
      const pid_t pid = launcher_.spawn(argv_of(sv), log, error);
      if (pid < 0) {
        return false;
      }
      pids_[sv.name] = pid;
      all_.push_back(pid);
    }
    return true;
  }

  void drain_heartbeats() {
    heartbeats_.clear();
    transport_.poll_heartbeats(heartbeats_);
    const double now_s = clock_.now_s();
    for (auto& h : heartbeats_) {
      last_hb_[h.process] = h;
      heard_at_s_[h.process] = now_s;
      last_heard_s_[h.process] = now_s;
    }
  }

  /// "lunar-NAME (pid P) stalled: ..." for the DDS service whose heartbeats stopped first, for
  /// longer than --heartbeat-timeout-s while another service's go on (a bench that itself fell
  /// behind sees every heartbeat late, and blames none), else "". A stopped or hung process
  /// sends none; a service waiting in lockstep still does (every 250 ms).
  std::string stalled_service() {
    const double now_s = clock_.now_s();
    const double limit_s = opts_.heartbeat_timeout_s;
    // The bench itself was held (suspended, frozen, starved) between two looks: every service's
    // silence since is the bench's, not theirs; they are given the limit afresh. So too while a
    // restart settles: the writers block on the dead reader's full history until its
    // participant's lease runs out (kParticipantLeaseS).
    const bool held = last_stall_check_s_ >= 0.0 && now_s - last_stall_check_s_ > limit_s / 2;
    if (held) {
      spdlog::warn("the bench was held {:.1f} s between two looks: every service's silence counts afresh",
                   now_s - last_stall_check_s_);
    }
    if (held || now_s < stall_grace_until_s_) {
      for (auto& kv : heard_at_s_) {
        kv.second = now_s;
      }
    }
    last_stall_check_s_ = now_s;
    // A silent one the kernel says is stopped, else the one silent longest: a stalled sensor
    // emulator soon blocks the plant's writes, and the plant's heartbeats stop with its.
    const Service* oldest = nullptr;
    double oldest_s = now_s - limit_s;
    bool oldest_stopped = false;
    // A process the kernel says is stopped is stalled once silent that long, however the bench
    // fared meanwhile (its silence is counted from its last heartbeat ever heard).
    for (const auto& sv : services_) {
      const auto at = last_heard_s_.find(sv.name);
      if (!sv.dds || at == last_heard_s_.end()) {
        continue;
      }
      // a restarted one is silent from its restart, not from its predecessor's last heartbeat
      const auto restarted = restarted_at_s_.find(sv.name);
      const double since = restarted == restarted_at_s_.end() ? at->second : std::max(at->second, restarted->second);
      if (since < now_s - limit_s && since < oldest_s && launcher_.stopped(pids_[sv.name])) {
        oldest = &sv;
        oldest_s = since;
        oldest_stopped = true;
      }
    }
    const bool any_fresh = std::any_of(heard_at_s_.begin(), heard_at_s_.end(),
                                       [&](const auto& kv) { return now_s - kv.second < limit_s / 2; });
    if (!any_fresh && oldest == nullptr) {
      return "";
    }
    for (const auto& sv : services_) {
      if (oldest_stopped) {
        break;
      }
      const auto at = heard_at_s_.find(sv.name);
      if (!sv.dds || at == heard_at_s_.end() || at->second >= now_s - limit_s) {
        continue;
      }
      const bool is_stopped = launcher_.stopped(pids_[sv.name]);
      if ((is_stopped && !oldest_stopped) || (is_stopped == oldest_stopped && at->second < oldest_s) ||
          oldest == nullptr) {
        oldest = &sv;
        oldest_s = at->second;
        oldest_stopped = is_stopped;
      }
    }
    if (oldest != nullptr) {
      const auto hb = last_hb_.find(oldest->name);
      char text[160];
      if (hb != last_hb_.end()) {
        std::snprintf(text, sizeof text,
                      "no heartbeat for %.1f s (--heartbeat-timeout-s %.1f); its last at sim t = %.3f s",
                      now_s - oldest_s, limit_s, ns_to_s(hb->second.sim_time_ns));
      } else {
        std::snprintf(text, sizeof text, "no heartbeat for %.1f s (--heartbeat-timeout-s %.1f); none since it started",
                      now_s - oldest_s, limit_s);
      }
      if (oldest_stopped) {
        launcher_.resume(pids_[oldest->name]);  // the run is over; continued, it can stop cleanly
      }
      return "lunar-" + oldest->name + " (pid " + std::to_string(pids_[oldest->name]) + ") stalled: " + text +
             (oldest_stopped ? "; the process is stopped (SIGSTOP)" : "") + "; see " + log_path(oldest->name);
    }
    return "";
  }

  /// "lunar-NAME (pid P) died with exit code C (signal S); see LOG".
  std::string death_text(const std::string& n, pid_t pid, int code) const {
    return "lunar-" + n + " (pid " + std::to_string(pid) + ") died with exit code " + std::to_string(code) +
           (code > 128 ? " (signal " + std::to_string(code - 128) + ")" : std::string()) + "; see " + log_path(n);
  }

  /// The death of a service seen now: its record for the summary.
  ServiceDeath death_of(const std::string& n, pid_t pid, int code) const {
    const double now_s = clock_.now_s();
    ServiceDeath d;
    d.service = n;
    d.pid = pid;
    d.exit_code = code;
    d.sim_time_s = ns_to_s(last_truth_.sim_time_ns);
    if (auto k = killed_at_s_.find(pid); k != killed_at_s_.end()) {
      d.detected_after_s = now_s - k->second;
    }
    if (auto h = last_heard_s_.find(n); h != last_heard_s_.end()) {
      d.since_heartbeat_s = now_s - h->second;
    }
    return d;
  }

  /// Before START (no restart then): death_text() of the first service that exited, recorded
  /// as failed, else "".
  std::string dead_service() {
    for (const auto& sv : services_) {
      const std::string& n = sv.name;
      if (auto c = launcher_.poll(pids_[n])) {
        ServiceDeath d = death_of(n, pids_[n], *c);
        d.action = "failed";
        s_.deaths.push_back(d);
        return death_text(n, pids_[n], *c);
      }
    }
    return "";
  }

  /// The scenario's kill_service faults due at the truth's time: SIGKILL to the service's
  /// current process, once each.
  void apply_kill_faults() {
    for (std::size_t i = 0; i < sc_.faults.size(); ++i) {
      const FaultConfig& f = sc_.faults[i];
      if (f.type != "kill_service" || kills_done_.count(i) != 0 || last_truth_.sim_time_ns < s_to_ns(f.t_s)) {
        continue;
      }
      kills_done_.insert(i);
      const pid_t pid = pids_.at(f.service);
      spdlog::warn("fault kill_service: SIGKILL to lunar-{} (pid {}) at sim t = {:.3f} s (faults[{}], t_s {})",
                   f.service, pid, ns_to_s(last_truth_.sim_time_ns), i, f.t_s);
      killed_at_s_[pid] = clock_.now_s();
      launcher_.kill(pid);
    }
  }

  /// Every service that exited since the last look: restarted when the scenario's `restart:`
  /// allows it, else the run's end: "lunar-NAME (pid P) died with exit code C; see LOG". ""
  /// when the run goes on.
  std::string handle_deaths() {
    for (const auto& sv : services_) {
      const std::string& n = sv.name;
      const pid_t pid = pids_[n];
      const std::optional<int> code = launcher_.poll(pid);
      if (!code || (touchdown_ && *code == 0)) {
        continue;  // alive, or leaving cleanly after the plant's end
      }
      const double now_s = clock_.now_s();
      ServiceDeath d = death_of(n, pid, *code);
      std::string what = death_text(n, pid, *code);
      const bool monitor = n == "monitor";
      // The sensor emulator resumes from the plant's replay, which lockstep bounds, before the
      // plant's end (after it, nothing is left to answer).
      const bool imu_resumes = !opts_.realtime && !touchdown_;
      const bool may_restart = (monitor && sc_.restart.monitor) || (n == "imu" && sc_.restart.imu && imu_resumes);
      const int restarts_so_far = restarts_in_all();
      const int participant_id = kRestartParticipantIdBase + 1 + restarts_so_far;
      if (!may_restart || restarts_[n] >= sc_.restart.max_restarts || participant_id > kRestartParticipantIdLast) {
        d.action = "failed";
        s_.deaths.push_back(d);
        if (n == "imu" && sc_.restart.imu && !imu_resumes) {
          what += opts_.realtime ? " (not restarted: a sensor emulator resumes only in lockstep)"
                                 : " (not restarted: the plant's run had ended)";
        } else if (may_restart && restarts_[n] >= sc_.restart.max_restarts) {
          what += " (restarted " + std::to_string(restarts_[n]) + " times already: restart.max_restarts " +
                  std::to_string(sc_.restart.max_restarts) + ")";
        } else if (may_restart) {
          what += " (not restarted: the run's " + std::to_string(restarts_so_far) +
                  " restarts took every RTPS participant id a restart may have, " +
                  std::to_string(kRestartParticipantIdBase + 1) + " to " + std::to_string(kRestartParticipantIdLast) +
                  ")";
        }
        return what;
      }
      ++restarts_[n];
      if (monitor) {
        ++monitor_segment_;
      }
      std::string error;
      // The new process's log follows the old one's in the same file.
      const pid_t fresh = launcher_.spawn(argv_of(sv, participant_id), log_path(n), error);
      if (fresh < 0) {
        --restarts_[n];
        if (monitor) {
          --monitor_segment_;
        }
        d.action = "failed";
        s_.deaths.push_back(d);
        return what + "; its restart failed: " + error;
      }
      d.action = "restarted";
      d.new_pid = fresh;
      d.segment = monitor ? monitor_segment_ : 0;
      s_.deaths.push_back(d);
      pids_[n] = fresh;
      all_.push_back(fresh);
      heard_at_s_[n] = now_s;  // silent from here on, it is called stalled like any other
      restarted_at_s_[n] = now_s;
      last_hb_.erase(n);
      if (monitor) {
        announce_pending_ = opts_.live_port >= 0;  // its live stream: a new token, maybe a new port
      }
      stall_grace_until_s_ = now_s + kParticipantLeaseS + opts_.heartbeat_timeout_s;
      spdlog::warn("{} at sim t = {:.3f} s{}; restarted as pid {} (restart {} of at most {}), {}", what, d.sim_time_s,
                   d.detected_after_s ? fmt::format(", seen {:.0f} ms after the SIGKILL", *d.detected_after_s * 1e3)
                                      : std::string(),
                   fresh, restarts_[n], sc_.restart.max_restarts,
                   monitor ? "recording segment " + std::to_string(monitor_segment_)
                           : std::string("resuming from the plant's replay of the truth after the last command"));
    }
    return "";
  }

  /// What every service not yet ready waits for ("" when all are ready).
  std::string not_ready() const {
    std::string m;
    for (const auto& sv : services_) {
      if (!sv.dds) {
        continue;  // a board: the bridge reports its heartbeat
      }
      const std::string& n = sv.name;
      auto it = last_hb_.find(n);
      if (it == last_hb_.end()) {
        m += (m.empty() ? "" : "; ") + n + ": no heartbeat";
      } else if (it->second.state != ServiceState::kReady && it->second.state != ServiceState::kRunning) {
        m +=
            (m.empty() ? "" : "; ") + n + ": " + (it->second.info.empty() ? std::string("not ready") : it->second.info);
      }
    }
    // A service is READY once its own readers matched the bench's writers; the bench's writers
    // must have matched those readers too, or START and the handover state may never reach them.
    const auto dds_services =
        static_cast<int>(std::count_if(services_.begin(), services_.end(), [](const Service& sv) { return sv.dds; }));
    if (const int n = transport_.control_readers(); n < dds_services) {
      m += (m.empty() ? "" : "; ") + std::string("bench control matched ") + std::to_string(n) + " of " +
           std::to_string(dds_services) + " services";
    }
    if (const int n = transport_.handover_readers(); n < kHandoverReaders) {
      m += (m.empty() ? "" : "; ") + std::string("handover state matched ") + std::to_string(n) + " of " +
           std::to_string(kHandoverReaders) + " readers (monitor, flight computer)";
    }
    return m;
  }

  /// Waits until every service reports READY (all its endpoints matched); the ending otherwise.
  std::optional<Ending> wait_for_discovery() {
    const double deadline_s = clock_.now_s() + opts_.discovery_timeout_s;
    std::string dead;
    while (true) {
      drain_heartbeats();
      dead = dead_service();
      if (!dead.empty() || not_ready().empty() || transport_.shutdown_requested() || clock_.now_s() > deadline_s) {
        break;
      }
      transport_.wait_for(0.05, WakeOn::kHeartbeat);
    }
    if (transport_.shutdown_requested()) {
      return Ending{Verdict::kAborted, "interrupted during discovery"};
    }
    if (!dead.empty()) {
      return Ending{Verdict::kFailed, dead};
    }
    if (const std::string m = not_ready(); !m.empty()) {
      return Ending{Verdict::kFailed, "discovery timed out after " +
                                          std::to_string(static_cast<int>(opts_.discovery_timeout_s)) + " s: " + m};
    }
    return std::nullopt;
  }

  /// Everything the services get before the plant steps: the ground's handover state, the
  /// scenario's command timeline, time-tagged (sim_time_ns = execution time; guidance queues them
  /// and runs no cycle before START and the handover, so a lockstep run stays deterministic),
  /// then START. False when the handover could not be sent.
  bool send_timeline_and_start() {
    if (!transport_.send_handover(make_handover(sc_), setup_.run_id)) {
      return false;
    }
    spdlog::info("handover state sent");
    for (const CommandConfig& c : sc_.commands) {
      ControlMessage m;
      m.command = control_command(c.command);
      m.sim_time_ns = s_to_ns(c.t_s);
      m.lat_deg = c.lat_deg;
      m.lon_deg = c.lon_deg;
      m.run_id = setup_.run_id;
      transport_.send_control(m);
      spdlog::info("command {} for t = {:.3f} s sent", command_name(c.command), c.t_s);
    }
    ControlMessage start;
    start.command = ControlCommand::kStart;
    start.run_id = setup_.run_id;
    transport_.send_control(start);
    return true;
  }

  /// The run: until the plant reports the end, a service dies or fails, a shutdown request, or
  /// the wall-clock limit.
  Ending fly() {
    const double run_timeout_s = opts_.run_timeout_s > 0.0
                                     ? opts_.run_timeout_s
                                     : std::max(120.0, ns_to_s(sc_.duration_ns) * (opts_.realtime ? 1.5 : 1.0) + 60.0);
    const double run_t0_s = clock_.now_s();
    Progress progress(opts_.progress, clock_);
    std::string phase = "coast";
    Ending e;
    while (true) {
      transport_.wait_for(0.1, WakeOn::kEndReport);
      if (auto td = transport_.poll_end_report()) {
        touchdown_ = td->touchdown;
        end_ns_ = td->sim_time_ns;
      }
      if (auto t = transport_.poll_truth()) {
        last_truth_ = *t;
      }
      if (auto p = transport_.poll_phase()) {
        phase = *p;
        // The abort phase holds to the end of the run once entered: the newest status shows it.
        s_.guidance_aborted = s_.guidance_aborted || phase == guidance::phase_name(guidance::Phase::kAbort);
      }
      drain_heartbeats();
      const double sim_s = ns_to_s(last_truth_.sim_time_ns);
      const double w = clock_.now_s() - run_t0_s;
      progress.show(sim_s, last_truth_.altitude_m, last_truth_.speed_mps, phase.c_str(), w > 0 ? sim_s / w : 0.0);
      apply_kill_faults();
      if (const std::string d = handle_deaths(); !d.empty()) {
        e = {Verdict::kFailed, d};
        break;
      }
      if (announce_pending_) {
        // the restarted monitor announces itself once its heartbeat is back (OUT/live.json rewritten)
        if (auto m = last_hb_.find("monitor"); m != last_hb_.end() && (m->second.state == ServiceState::kReady ||
                                                                       m->second.state == ServiceState::kRunning)) {
          announce_pending_ = false;
          announce_live();
        }
      }
      if (touchdown_) {
        break;
      }
      if (transport_.shutdown_requested()) {
        e = {Verdict::kAborted, "interrupted by signal"};
        break;
      }
      // A stall first: a service that gave up waiting for a stalled one (the plant's lockstep
      // timeout) is not the cause.
      e.message = stalled_service();
      for (const auto& [n, h] : last_hb_) {
        if (h.state == ServiceState::kFailed && e.message.empty()) {
          e.message = "lunar-" + n + " failed: " + (h.info.empty() ? std::string("(it gave no reason)") : h.info);
        }
      }
      if (!e.message.empty()) {
        e.verdict = Verdict::kFailed;
        break;
      }
      if (w > run_timeout_s) {
        e = {Verdict::kFailed,
             "run timed out after " + std::to_string(static_cast<int>(run_timeout_s)) + " s of wall time"};
        break;
      }
    }
    progress.end();
    s_.run_wall_time_s = clock_.now_s() - run_t0_s;
    s_.sim_time_s = ns_to_s(last_truth_.sim_time_ns);
    return e;
  }

  /// Sends STOP and waits up to kStopWaitS for every service to exit; the plant's final
  /// heartbeat is the authority on steps and overruns.
  void stop_services() {
    ControlMessage stop;
    stop.command = ControlCommand::kStop;
    stop.run_id = setup_.run_id;
    // After the plant's end the services process every input up to its last instant before they
    // leave (the lockstep protocol, lunar/dds/lockstep.hpp): STOP names that instant. Without an
    // end (a failure, a signal, a timeout) it names none and they leave at once, and so in real
    // time, where best-effort samples may be lost and nothing waits for them.
    if (touchdown_ && !opts_.realtime) {
      stop.sim_time_ns = end_ns_;
    }
    transport_.send_control(stop);
    const double deadline_s = clock_.now_s() + kStopWaitS;
    while (clock_.now_s() < deadline_s) {
      drain_heartbeats();
      bool all_done = true;
      for (const auto& sv : services_) {
        all_done = !sv.stops || (launcher_.poll(pids_[sv.name]).has_value() && all_done);
      }
      if (all_done) {
        break;
      }
      clock_.sleep_for(0.02);
    }
    if (auto plant = last_hb_.find("plant"); plant != last_hb_.end()) {
      s_.steps = plant->second.steps;
      s_.overruns = plant->second.overruns;
      s_.sim_time_s = std::max(s_.sim_time_s, ns_to_s(plant->second.sim_time_ns));
    }
    s_.touchdown = touchdown_;
  }

  /// Stops whatever still runs, records every exit code, cleans up after killed services, reads
  /// the monitor's digest, judges, writes the summary; returns the exit code.
  int finish(Ending e) {
    const auto codes = stop_all(launcher_, all_, kTerminateGraceS, clock_);
    s_.processes.clear();
    for (const auto& sv : services_) {
      const std::string& n = sv.name;
      ProcessRecord rec{n, 0, std::nullopt};
      if (auto it = pids_.find(n); it != pids_.end()) {
        rec.pid = it->second;
        if (auto c = codes.find(it->second); c != codes.end()) {
          rec.exit_code = c->second;
        }
      }
      s_.processes.push_back(rec);
    }
    s_.wall_time_s = clock_.now_s() - t0_s_;
    // A service killed by a signal cannot delete its shared-memory segments, nor release the
    // ports it sent to (the bench's own among them): with the bench off the bus too, remove
    // what this run created and no live process uses. After a clean run a port's mutex can be
    // left as well (a participant attaching to a port while its owner leaves; seen once in 255
    // CI tests): then only the files of this run's domain's ports are swept.
    transport_.close();
    bool killed = false;
    for (const auto& [pid, code] : codes) {
      killed = killed || code > 128;
    }
    for (const auto& n : remove_orphan_dds_shm(setup_.shm_before, setup_.domain_id, setup_.shm_dir, !killed)) {
      if (killed) {
        spdlog::warn("removed shared memory {}/{} left by a killed service", setup_.shm_dir, n);
      } else {
        spdlog::info("removed shared memory {}/{} of this run's domain that no process uses", setup_.shm_dir, n);
      }
    }
    // The monitor's digest of every sample of every writer, segment by segment (one more per
    // restart; a killed monitor's segment has none: its recording is cut short).
    for (int g = 0; g <= monitor_segment_; ++g) {
      RecordingSegment seg;
      seg.segment = g;
      seg.file = (fs::path(s_.out_dir) / segment_file("recording", "mcap", g)).string();
      std::ifstream dj(fs::path(s_.out_dir) / segment_file("digest", "json", g));
      if (dj) {
        try {
          const auto j = nlohmann::json::parse(dj);
          s_.digest += (s_.digest.empty() ? "" : "+") + j.value("digest", std::string());
          seg.complete = true;
          seg.samples = j.value("samples", 0ULL);
          seg.gaps = j.value("gaps", 0ULL);
          seg.before_first = j.value("before_first", 0ULL);
          seg.non_finite = j.value("non_finite", 0ULL);
          s_.samples += seg.samples;
          s_.gaps += seg.gaps;
          s_.non_finite += seg.non_finite;
        } catch (const std::exception&) {
          s_.message += " (" + segment_file("digest", "json", g) + " unreadable)";
        }
      }
      s_.segments.push_back(seg);
    }
    if (e.verdict != Verdict::kFailed && !opts_.realtime && s_.gaps > 0) {
      e.verdict = Verdict::kFailed;  // lockstep loses nothing: a gap is a fault of the bench
      s_.message = "the monitor found " + std::to_string(s_.gaps) + " samples missing (see digest.json)";
    }
    s_.verdict = e.verdict;
    judge_run(s_, sc_);
    for (const auto& p : s_.processes) {
      if (e.verdict != Verdict::kFailed && p.exit_code && *p.exit_code != 0) {
        s_.verdict = Verdict::kFailed;
        s_.message = "lunar-" + p.name + " exited with code " + std::to_string(*p.exit_code);
      }
    }
    if (s_.message.empty()) {
      s_.message = e.message;
    }
    if (s_.verdict == Verdict::kCrashed && s_.message.empty()) {
      s_.message = "the lander CRASHED";
    }
    judge_trajectory(s_, sc_);
    write_outputs(s_, opts_);
    return exit_code(s_, sc_.expect_verdict);
  }

  const RunOptions& opts_;
  const Scenario& sc_;
  const BenchSetup& setup_;
  ProcessLauncher& launcher_;
  BenchTransport& transport_;
  Clock& clock_;
  RunSummary& s_;

  double t0_s_ = 0.0;
  std::map<std::string, pid_t> pids_;
  std::vector<pid_t> all_;
  std::vector<ServiceHeartbeat> heartbeats_;
  std::map<std::string, ServiceHeartbeat> last_hb_;
  std::map<std::string, double> heard_at_s_;      ///< the bench's clock when each was last heard [s]
  double last_stall_check_s_ = -1.0;              ///< the bench's clock at the last stalled_service()
  double stall_grace_until_s_ = -1.0;             ///< no stall is called before this (a restart settling)
  std::map<std::string, double> restarted_at_s_;  ///< the bench's clock at each one's last restart
  std::map<std::string, int> restarts_;           ///< restarts so far, by service
  /// Restarts so far of every service (each took a participant id of its own).
  int restarts_in_all() const {
    int n = 0;
    for (const auto& kv : restarts_) {
      n += kv.second;
    }
    return n;
  }
  int monitor_segment_ = 0;                     ///< the monitor's recording segment (its restarts)
  std::set<std::size_t> kills_done_;            ///< kill_service faults applied (index in sc_.faults)
  std::map<pid_t, double> killed_at_s_;         ///< the bench's clock at its SIGKILL of each pid
  std::map<std::string, double> last_heard_s_;  ///< the bench's clock at each one's last heartbeat (never reset)
  bool announce_pending_ = false;               ///< a restarted monitor's live stream is still to be announced
  TruthProgress last_truth_;
  std::optional<Touchdown> touchdown_;
  std::int64_t end_ns_ = 0;  ///< the plant's last instant, from its end report
  std::vector<Service> services_;
};

}  // namespace

std::string guidance_can_interface(const RunOptions& opts) {
  if (opts.guidance == "dds") {
    return "";
  }
  if (opts.guidance.rfind("can:", 0) == 0 && opts.guidance.size() > 4 && opts.guidance.size() <= 4 + 15) {
    return opts.guidance.substr(4);
  }
  throw ConfigError("--guidance " + opts.guidance +
                    ": must be dds or can:IFACE (a CAN interface name of 1 to 15 characters)");
}

void check_service_faults(const RunOptions& opts, const Scenario& sc) {
  const std::vector<Service> services = services_of(opts);
  for (std::size_t i = 0; i < sc.faults.size(); ++i) {
    const FaultConfig& f = sc.faults[i];
    if (f.type != "kill_service") {
      continue;
    }
    const std::string field = sc.file + ": faults[" + std::to_string(i) + "]";
    if (opts.inprocess) {
      throw ConfigError(field + ".type = kill_service: needs the services as processes (not --inprocess)");
    }
    if (std::none_of(services.begin(), services.end(), [&](const Service& sv) { return sv.name == f.service; })) {
      std::string names;
      for (const auto& sv : services) {
        names += (names.empty() ? "" : ", ") + sv.name;
      }
      throw ConfigError(field + ".service = " + f.service + ": not a service of this run (" + names + ")");
    }
  }
}

void check_hosts(const RunOptions& opts, const HostsConfig& hosts) {
  const std::vector<Service> services = services_of(opts);
  for (const auto& [service, host] : hosts.host_of) {
    if (std::none_of(services.begin(), services.end(), [&](const Service& sv) { return sv.name == service; })) {
      std::string names;
      for (const auto& sv : services) {
        if (sv.dds) {
          names += (names.empty() ? "" : ", ") + sv.name;
        }
      }
      throw ConfigError(hosts.file + ": services." + service + " = " + host + ": not a service of this run (" + names +
                        ")");
    }
  }
}

RunSummary begin_summary(const RunOptions& opts, const Scenario& sc) {
  RunSummary s;
  s.scenario = sc.name;
  s.scenario_file = opts.scenario_file;
  s.secure = opts.secure;
  s.hosts_file = opts.hosts_file;
  s.out_dir = opts.out_dir.empty() ? "out/" + sc.name : opts.out_dir;
  std::error_code ec;
  fs::create_directories(fs::path(s.out_dir) / "logs", ec);
  if (ec || ::access(s.out_dir.c_str(), W_OK) != 0) {
    throw ConfigError((opts.out_dir.empty() ? "the output folder " : "--out ") + s.out_dir +
                      ": cannot create or write it" + (ec ? ": " + ec.message() : std::string()));
  }
  return s;
}

void write_outputs(const RunSummary& s, const RunOptions& opts) {
  const std::string text = to_json(s).dump(2) + "\n";
  std::ofstream(fs::path(s.out_dir) / "summary.json") << text;
  if (!opts.json_file.empty()) {
    std::ofstream out(opts.json_file);
    out << text;
    if (!out) {
      std::cerr << "lunar-bench: cannot write --json " << opts.json_file << "\n";
    }
  }
  std::cout << human_summary(s) << std::flush;
}

int run_supervised(const RunOptions& opts, const Scenario& sc, const BenchSetup& setup, ProcessLauncher& launcher,
                   BenchTransport& transport, Clock& clock, RunSummary& s) {
  s.mode = opts.realtime ? "realtime" : "lockstep";
  s.domain_id = setup.domain_id;
  return Supervisor(opts, sc, setup, launcher, transport, clock, s).run();
}

int run_inprocess_mode(const RunOptions& opts, const Scenario& sc, RunSummary& s, Clock& clock) {
  s.mode = "inprocess";
  Progress progress(opts.progress, clock);
  const double t0_s = clock.now_s();
  struct Ctx {
    Progress* p;
    Clock* clock;
    double t0_s;
  } ctx{&progress, &clock, t0_s};
  std::ofstream trace(fs::path(s.out_dir) / "guidance_trace.csv");
  TrajectoryRecorder trajectory{MoonModel(sc.moon)};  // as the monitor records it
  const InprocessResult r = run_inprocess(
      sc,
      [](const plant::Truth& t, void* u) {
        auto* c = static_cast<Ctx*>(u);
        const double w = c->clock->now_s() - c->t0_s;
        c->p->show(ns_to_s(t.t_ns), t.altitude_m, t.v_rel_I_mps.norm(), "-", w > 0 ? ns_to_s(t.t_ns) / w : 0.0);
      },
      &ctx, 2000, &trace, &trajectory);
  progress.end();
  std::ofstream(fs::path(s.out_dir) / "trajectory.csv") << [&] {
    std::ostringstream os;
    trajectory.write_csv(os);
    return os.str();
  }();
  s.wall_time_s = clock.now_s() - t0_s;
  s.run_wall_time_s = s.wall_time_s;
  s.sim_time_s = r.sim_time_s;
  s.steps = r.steps;
  s.touchdown = r.touchdown;
  s.guidance_aborted = r.guidance_aborted;
  s.safe_mode_entries = r.safe_mode_entries;
  for (const auto& [service, values] : r.applied) {
    if (const std::string e = write_applied(s.out_dir, service, values); !e.empty()) {
      std::cerr << "lunar-bench: applied parameters not written: " << e << "\n";
    }
  }
  s.verdict = Verdict::kLanded;  // placeholder, judged below
  judge_run(s, sc);
  s.message = s.verdict == Verdict::kCrashed ? "the lander CRASHED" : "";
  judge_trajectory(s, sc);
  write_outputs(s, opts);
  return exit_code(s, sc.expect_verdict);
}

}  // namespace lunar::bench
