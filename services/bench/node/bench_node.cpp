#include "node/bench_node.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include "lunar/bench/flight.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/geometry.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/participant.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/guidance/guidance_core.hpp"

namespace lunar::bench {
namespace {

msg::BenchCommand to_msg(ControlCommand c) {
  switch (c) {
    case ControlCommand::kStart:
      return msg::CMD_START;
    case ControlCommand::kStop:
      return msg::CMD_STOP;
    case ControlCommand::kArm:
      return msg::CMD_ARM;
    case ControlCommand::kDescend:
      return msg::CMD_DESCEND;
    case ControlCommand::kAbort:
      return msg::CMD_ABORT;
    case ControlCommand::kRetarget:
      return msg::CMD_RETARGET;
  }
  return msg::CMD_STOP;
}

ServiceState from_msg(msg::ProcessState s) {
  switch (s) {
    case msg::PROC_STARTING:
      return ServiceState::kStarting;
    case msg::PROC_READY:
      return ServiceState::kReady;
    case msg::PROC_RUNNING:
      return ServiceState::kRunning;
    case msg::PROC_STOPPING:
      return ServiceState::kStopping;
    case msg::PROC_FAILED:
      return ServiceState::kFailed;
  }
  return ServiceState::kFailed;
}

guidance::Phase from_msg(msg::GuidancePhase p) {
  switch (p) {
    case msg::PHASE_COAST:
      return guidance::Phase::kCoast;
    case msg::PHASE_IGNITION_WAIT:
      return guidance::Phase::kIgnitionWait;
    case msg::PHASE_BRAKING:
      return guidance::Phase::kBraking;
    case msg::PHASE_TERMINAL:
      return guidance::Phase::kTerminal;
    case msg::PHASE_TOUCHDOWN:
      return guidance::Phase::kTouchdown;
    case msg::PHASE_ABORT:
      return guidance::Phase::kAbort;
    case msg::PHASE_FAULT:
      return guidance::Phase::kFault;
  }
  return guidance::Phase::kFault;
}

Touchdown from_msg(const msg::TouchdownReport& m) {
  Touchdown t;
  t.reason = m.outcome() == msg::OUTCOME_CONTACT      ? EndReason::kContact
             : m.outcome() == msg::OUTCOME_TIME_LIMIT ? EndReason::kTimeLimit
                                                      : EndReason::kPropellantExhausted;
  t.propellant_exhausted = t.reason == EndReason::kPropellantExhausted;
  t.vertical_speed_mps = m.vertical_speed_mps();
  t.horizontal_speed_mps = m.horizontal_speed_mps();
  t.tilt_deg = m.tilt_deg();
  t.miss_distance_m = m.miss_distance_m();
  t.downrange_error_m = m.downrange_error_m();
  t.crossrange_error_m = m.crossrange_error_m();
  t.propellant_used_kg = m.propellant_used_kg();
  t.propellant_left_kg = m.propellant_left_kg();
  t.time_s = m.time_s();
  t.altitude_m = m.altitude_m();
  return t;
}

/// The bench's participant: BenchControl and HandoverState writers; Heartbeat, TouchdownReport, TruthState and
/// GuidanceStatus readers. The shutdown handler is installed before any DDS entity exists; close()
/// deletes them all (the participant last), after which sends are refused and polls find nothing.
class DdsTransport final : public BenchTransport {
 public:
  /// profile: the bench's participant profile (lunar_bench_participant, or the hosts file's).
  DdsTransport(int domain_id, const std::string& profiles, const std::string& profile, const std::string& security_dir)
      : shutdown_(&waker_), bus_(std::make_unique<Bus>(domain_id, profiles, profile, security_dir, waker_)) {}

  bool send_handover(const guidance::Handover& h, std::uint64_t run_id) override {
    if (!bus_) {
      return false;
    }
    msg::HandoverState m;
    m.header().source("bench");
    m.header().seq(++handover_seq_);
    m.header().sim_time_ns(h.t_ns);
    m.r_I_m(to_array(h.r_I_m));
    m.v_I_mps(to_array(h.v_I_mps));
    m.q_IB({h.q_IB.w(), h.q_IB.x(), h.q_IB.y(), h.q_IB.z()});
    m.cov_rv(h.cov_rv);
    m.attitude_sigma_rad(to_array(h.attitude_sigma_rad));
    m.run_id(run_id);
    return bus_->handover_w.write(m);
  }

  bool send_control(const ControlMessage& c) override {
    if (!bus_) {
      return false;
    }
    msg::BenchControl m;
    m.header().source("bench");
    m.header().seq(++control_seq_);
    m.header().sim_time_ns(c.sim_time_ns);
    m.command(to_msg(c.command));
    m.lat_deg(c.lat_deg);
    m.lon_deg(c.lon_deg);
    m.run_id(c.run_id);
    return bus_->control_w.write(m);
  }

  void poll_heartbeats(std::vector<ServiceHeartbeat>& out) override {
    if (!bus_) {
      return;
    }
    std::vector<msg::Heartbeat> hbs;
    bus_->heartbeat_r.take_all(hbs);
    for (const auto& h : hbs) {
      out.push_back({h.process().to_string(), from_msg(h.state()), h.info().to_string(), h.steps(), h.overruns(),
                     h.header().sim_time_ns()});
    }
  }
  std::optional<EndReport> poll_end_report() override {
    if (!bus_) {
      return std::nullopt;
    }
    return newest(bus_->touchdown_r, [](const msg::TouchdownReport& m) {
      return EndReport{from_msg(m), m.header().sim_time_ns()};
    });
  }
  std::optional<TruthProgress> poll_truth() override {
    if (!bus_) {
      return std::nullopt;
    }
    return newest(bus_->truth_r, [](const msg::TruthState& m) {
      return TruthProgress{m.header().sim_time_ns(), m.altitude_m(), vec_from_array(m.v_rel_I_mps()).norm()};
    });
  }
  std::optional<std::string> poll_phase() override {
    if (!bus_) {
      return std::nullopt;
    }
    return newest(bus_->status_r,
                  [](const msg::GuidanceStatus& m) { return std::string(guidance::phase_name(from_msg(m.phase()))); });
  }

  void wait_for(double seconds, WakeOn wake) override {
    const auto arrived = [&] {
      return shutdown_.requested() ||
             (bus_ && (wake == WakeOn::kHeartbeat ? bus_->heartbeat_r.queued() : bus_->touchdown_r.queued()) > 0);
    };
    waker_.wait_for(arrived,
                    std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(seconds)));
  }
  bool shutdown_requested() const override { return shutdown_.requested(); }

  int control_readers() const override { return bus_ ? bus_->control_w.matched() : 0; }
  int handover_readers() const override { return bus_ ? bus_->handover_w.matched() : 0; }

  void close() override { bus_.reset(); }

 private:
  /// Every DDS entity of the bench, declared in creation order (deleted in reverse).
  struct Bus {
    Bus(int domain_id, const std::string& profiles, const std::string& profile, const std::string& security_dir,
        dds::Waker& waker)
        : participant({domain_id, profiles, profile, "bench", -1, security_dir}),
          control_w(participant, "lunar_control_writer", &waker),
          handover_w(participant, "lunar_control_writer", &waker),
          heartbeat_r(participant, "lunar_heartbeat_reader", &waker),
          touchdown_r(participant, "lunar_control_reader", &waker),
          truth_r(participant, "lunar_telemetry_reader", nullptr, dds::kTruthProgressTopic),
          status_r(participant, "lunar_telemetry_reader", nullptr, dds::kStatusProgressTopic) {}
    dds::Participant participant;
    dds::Writer<msg::BenchControl> control_w;
    dds::Writer<msg::HandoverState> handover_w;
    dds::Reader<msg::Heartbeat> heartbeat_r;
    dds::Reader<msg::TouchdownReport> touchdown_r;
    dds::Reader<msg::TruthState> truth_r;
    dds::Reader<msg::GuidanceStatus> status_r;
  };

  /// Takes every queued sample of r and converts the newest one.
  template <class T, class Convert>
  static auto newest(dds::Reader<T>& r, Convert convert) -> std::optional<decltype(convert(std::declval<T>()))> {
    std::vector<T> samples;
    r.take_all(samples);
    if (samples.empty()) {
      return std::nullopt;
    }
    return convert(samples.back());
  }

  dds::Waker waker_;
  dds::ShutdownSignal shutdown_;
  std::unique_ptr<Bus> bus_;
  std::uint32_t control_seq_ = 0;
  std::uint32_t handover_seq_ = 0;
};

}  // namespace

namespace fs = std::filesystem;

std::string prepare_security(const std::string& given_dir, const std::string& out_dir, ProcessLauncher& launcher) {
  const std::vector<std::string> ids = {"bench", "monitor", "plant", "imu", "guidance", "can-bridge"};
  const auto complete = [&](const std::string& dir) {
    for (const auto& id : ids) {
      for (const auto& f : dds::security_files(dir, id)) {
        if (!std::ifstream(f)) {  // readable, as the service that loads it needs
          return f;
        }
      }
    }
    return std::string();
  };
  if (!given_dir.empty()) {
    if (const std::string missing = complete(given_dir); !missing.empty()) {
      throw ConfigError("--security-dir " + given_dir + ": " + missing +
                        ": cannot read the file (deploy/security/make-security.sh " + given_dir + " makes them)");
    }
    spdlog::info("DDS Security: every participant secured with the files of {}", fs::absolute(given_dir).string());
    return fs::absolute(given_dir).string();
  }
  const std::string dir = fs::absolute(fs::path(out_dir) / "security").string();
  if (complete(dir).empty()) {
    spdlog::info("DDS Security: the certificates and permissions in {}", dir);
    return dir;
  }
  const std::string script = dds::security_script();
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "logs", ec);
  const std::string log = (fs::path(out_dir) / "logs" / "security.log").string();
  std::string error;
  const pid_t pid = spawn_process({"/bin/bash", script, dir}, log, SpawnOptions{true, false}, error);
  if (pid < 0) {
    throw ConfigError("--secure: " + error);
  }
  // openssl takes about 2 s for the six identities; a script still running after 60 s is stuck.
  constexpr double kScriptLimitS = 60.0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kScriptLimitS);
  std::optional<int> code;
  while (!(code = launcher.poll(pid)).has_value()) {
    if (std::chrono::steady_clock::now() > deadline) {
      launcher.kill(pid);
      for (int i = 0; i < 250 && !launcher.poll(pid).has_value(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      throw ConfigError("--secure: " + script + " " + dir + " did not finish within 60 s (killed); see " + log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (*code != 0 || !complete(dir).empty()) {
    throw ConfigError("--secure: " + script + " " + dir + " failed (exit " + std::to_string(*code) + "); see " + log);
  }
  spdlog::info("DDS Security: new CAs, certificates and permissions in {}", dir);
  return dir;
}

int run_bench(const RunOptions& opts, ProcessLauncher& launcher) {
  const Scenario sc = load_scenario(opts.scenario_file);
  load_flight_for(sc);  // refused at start (exit 2) when it contradicts the scenario
  check_service_faults(opts, sc);
  const HostsConfig hosts = opts.hosts_file.empty() ? HostsConfig{} : load_hosts(opts.hosts_file);
  check_hosts(opts, hosts);
  RunSummary s = begin_summary(opts, sc);
  SteadyClock clock;
  if (opts.inprocess) {
    if (opts.secure) {
      throw ConfigError("--secure: secures the DDS participants of the multi-process bench; --inprocess has none");
    }
    if (!opts.hosts_file.empty()) {
      throw ConfigError("--hosts: places the processes of the multi-process bench; --inprocess has none");
    }
    return run_inprocess_mode(opts, sc, s, clock);
  }
  BenchSetup setup;
  setup.domain_id = dds::resolve_domain_id(opts.domain_id);
  setup.profiles_file = opts.profiles_file.empty() ? dds::default_profiles_file() : opts.profiles_file;
  setup.run_id = (static_cast<std::uint64_t>(::getpid()) << 32) ^
                 static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  // Dead ports of this domain left by an earlier run would mislead this run's participants
  // (remove_dead_dds_shm): gone before the first of them, the bench's own, exists; and so do the
  // segments an earlier crash left, which no process would ever remove.
  for (const auto& n : remove_dead_dds_shm(setup.domain_id, setup.shm_dir)) {
    if (dds_shm_port(n)) {
      spdlog::info("removed shared memory {}/{} of a dead port of domain {}", setup.shm_dir, n, setup.domain_id);
    } else {
      spdlog::info("removed shared memory {}/{} made over a minute ago that no process uses (a crash's)", setup.shm_dir,
                   n);
    }
  }
  if (opts.secure) {
    setup.security_dir = prepare_security(opts.security_dir, s.out_dir, launcher);
  }
  setup.hosts = hosts;
  setup.shm_before = list_dds_shm(setup.shm_dir);  // before the bench's own participant
  DdsTransport transport(setup.domain_id, setup.profiles_file,
                         setup.hosts.dds_profile.empty() ? "lunar_bench_participant" : setup.hosts.dds_profile,
                         setup.security_dir);
  return run_supervised(opts, sc, setup, launcher, transport, clock, s);
}

}  // namespace lunar::bench
