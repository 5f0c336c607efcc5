#include "node/bench_node.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>

#include "lunar/bench/flight.hpp"
#include "lunar/common/geometry.hpp"
#include "lunar/dds/endpoints.hpp"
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
  DdsTransport(int domain_id, const std::string& profiles)
      : shutdown_(&waker_), bus_(std::make_unique<Bus>(domain_id, profiles, waker_)) {}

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
    Bus(int domain_id, const std::string& profiles, dds::Waker& waker)
        : participant({domain_id, profiles, "lunar_bench_participant", "bench"}),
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

int run_bench(const RunOptions& opts, ProcessLauncher& launcher) {
  const Scenario sc = load_scenario(opts.scenario_file);
  load_flight_for(sc);  // refused at start (exit 2) when it contradicts the scenario
  check_service_faults(opts, sc);
  RunSummary s = begin_summary(opts, sc);
  SteadyClock clock;
  if (opts.inprocess) {
    return run_inprocess_mode(opts, sc, s, clock);
  }
  BenchSetup setup;
  setup.domain_id = dds::resolve_domain_id(opts.domain_id);
  setup.profiles_file = opts.profiles_file.empty() ? dds::default_profiles_file() : opts.profiles_file;
  setup.run_id = (static_cast<std::uint64_t>(::getpid()) << 32) ^
                 static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  // Dead ports of this domain left by an earlier run would mislead this run's participants
  // (remove_dead_dds_ports): gone before the first of them, the bench's own, exists.
  for (const auto& n : remove_dead_dds_ports(setup.domain_id, setup.shm_dir)) {
    spdlog::info("removed shared memory {}/{} of a dead port of domain {}", setup.shm_dir, n, setup.domain_id);
  }
  setup.shm_before = list_dds_shm(setup.shm_dir);  // before the bench's own participant
  DdsTransport transport(setup.domain_id, setup.profiles_file);
  return run_supervised(opts, sc, setup, launcher, transport, clock, s);
}

}  // namespace lunar::bench
