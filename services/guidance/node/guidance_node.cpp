#include "node/guidance_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/guidance/flight_config.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/guidance/msg_conversions.hpp"

namespace lunar::guidance {
namespace {

using namespace std::chrono_literals;

/// The schedule of the flight software's own rates (a sample is due at multiples of its period).
struct FlightSchedule {
  FlightRates r;
  bool imu_due(std::int64_t t_ns) const { return t_ns > 0 && is_due(t_ns, r.imu_period_ns); }
  bool altimeter_due(std::int64_t t_ns) const { return t_ns > 0 && is_due(t_ns, r.altimeter_period_ns); }
  bool velocimeter_due(std::int64_t t_ns) const { return t_ns > 0 && is_due(t_ns, r.velocimeter_period_ns); }
  std::int64_t guidance_period_ns() const { return r.guidance_period_ns; }
};

void stamp(msg::SampleHeader& h, std::int64_t t_ns, std::uint32_t seq) {
  h.sim_time_ns(t_ns);
  h.seq(seq);
  h.source("guidance");
}

}  // namespace

int run_guidance_node(const dds::ServiceOptions& opts) {
  const Config cfg = load_flight_config(opts.flight_file);
  GuidanceCore core(cfg);
  const FlightSchedule sched{cfg.rates};

  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant(
      {dds::resolve_domain_id(opts.domain_id), opts.profiles_file, "lunar_participant", "guidance"});
  const std::string wprof = opts.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Reader<msg::ImuSample> imu_r(participant, rprof, &waker);
  dds::Reader<msg::AltimeterSample> alt_r(participant, rprof, &waker);
  dds::Reader<msg::VelocimeterSample> vel_r(participant, rprof, &waker);
  dds::Reader<msg::BenchControl> control_r(participant, "lunar_control_reader", &waker);
  dds::Reader<msg::HandoverState> handover_r(participant, "lunar_control_reader", &waker);
  dds::Writer<msg::ThrustCommand> cmd_w(participant, wprof, &waker);
  dds::Writer<msg::NavState> nav_w(participant, wprof, &waker);
  dds::Writer<msg::GuidanceStatus> status_w(participant, wprof, &waker);
  dds::HeartbeatPublisher heartbeat(participant, "guidance", &waker);

  std::uint64_t errors = 0;
  bool stop = false;
  bool started = false;  // CMD_START seen: every time-tagged command sent before it is queued
  std::vector<msg::BenchControl> controls;
  std::vector<msg::HandoverState> handovers;
  const auto poll_handover = [&] {
    handovers.clear();
    handover_r.take_all(handovers);
    for (const auto& h : handovers) {
      if (opts.run_id != 0 && h.run_id() != opts.run_id) {
        continue;
      }
      const HandoverCheck c = core.handover(to_core(h));
      if (c == HandoverCheck::kAccepted) {
        spdlog::info("handover state accepted (epoch t = {} ns)", h.header().sim_time_ns());
      } else {
        ++errors;
        spdlog::error("handover state (seq {}) rejected: {}", h.header().seq(), handover_check_name(c));
      }
    }
  };
  const auto poll_control = [&] {
    controls.clear();
    control_r.take_all(controls);
    for (const auto& c : controls) {
      if (opts.run_id != 0 && c.run_id() != opts.run_id) {
        continue;
      }
      OperatorCommand oc;
      switch (to_core(c, oc)) {
        case ControlKind::kStop:
          stop = true;
          continue;
        case ControlKind::kStart:
          started = true;
          continue;
        case ControlKind::kUnknown:
          ++errors;
          continue;
        case ControlKind::kCommand:
          break;
      }
      if (!core.enqueue(oc)) {
        spdlog::warn("operator command {} at t = {} ns rejected (queue full or bad site)",
                     static_cast<int>(c.command()), oc.t_ns);
      } else {
        spdlog::info("operator command {} queued for t = {} ns", static_cast<int>(c.command()), oc.t_ns);
      }
    }
  };
  const auto missing = [&]() -> std::string {
    std::string m;
    if (imu_r.matched() < 1) m += " ImuSample writer (imu)";
    if (alt_r.matched() < 1) m += " AltimeterSample writer (imu)";
    if (vel_r.matched() < 1) m += " VelocimeterSample writer (imu)";
    if (cmd_w.matched() < 2) m += " ThrustCommand readers (plant, monitor)";
    if (nav_w.matched() < 1) m += " NavState reader (monitor)";
    if (status_w.matched() < 1) m += " GuidanceStatus reader (monitor)";
    if (control_r.matched() < 1) m += " BenchControl writer (bench)";
    if (handover_r.matched() < 1) m += " HandoverState writer (bench)";
    return m;
  };

  Inputs in;
  std::int64_t t_g = 0;          // next guidance cycle
  std::int64_t imu_done_ns = 0;  // newest IMU stamp taken into a cycle
  std::int64_t newest_alt_ns = 0;
  std::int64_t newest_vel_ns = 0;
  std::uint32_t cmd_seq = 0;
  std::uint32_t nav_seq = 0;
  std::uint32_t status_seq = 0;
  std::uint64_t cycles = 0;
  msg::ImuSample imu_msg;
  msg::AltimeterSample alt_msg;
  msg::VelocimeterSample vel_msg;

  // Moves the samples stamped <= t_g into the cycle's inputs; true when the cycle may run.
  const auto gather = [&]() -> bool {
    while (imu_r.peek(imu_msg) && imu_msg.header().sim_time_ns() <= t_g) {
      imu_r.pop(imu_msg);
      if (in.imu_count < kMaxImuPerCycle) {
        in.imu[in.imu_count++] = to_core(imu_msg);
      } else {
        ++errors;
      }
      imu_done_ns = imu_msg.header().sim_time_ns();
    }
    while (alt_r.peek(alt_msg) && alt_msg.header().sim_time_ns() <= t_g) {
      alt_r.pop(alt_msg);
      in.altimeter =
          AltimeterInput{alt_msg.header().sim_time_ns(), alt_msg.range_m(), alt_msg.valid(), alt_msg.contact()};
      newest_alt_ns = alt_msg.header().sim_time_ns();
    }
    while (vel_r.peek(vel_msg) && vel_msg.header().sim_time_ns() <= t_g) {
      vel_r.pop(vel_msg);
      in.velocimeter =
          VelocimeterInput{vel_msg.header().sim_time_ns(), vec_from_array(vel_msg.v_rel_B_mps()), vel_msg.valid()};
      newest_vel_ns = vel_msg.header().sim_time_ns();
    }
    const bool imu_ok = !sched.imu_due(t_g) || imu_done_ns >= t_g;
    if (opts.realtime) {
      // Real time: run once the IMU reached the cycle time (or went past it: a lost sample).
      return imu_ok || (imu_r.peek(imu_msg) && imu_msg.header().sim_time_ns() > t_g);
    }
    return imu_ok && (!sched.altimeter_due(t_g) || newest_alt_ns >= t_g) &&
           (!sched.velocimeter_due(t_g) || newest_vel_ns >= t_g);
  };

  while (!shutdown.requested() && !stop) {
    bool ready_cycle = false;
    waker.wait_for(
        [&] {
          poll_control();
          poll_handover();
          // No cycle before START and the handover: the scripted commands, sent before START,
          // are queued by then, and the navigation starts from the ground's state.
          ready_cycle = heartbeat.state() != msg::PROC_STARTING && started && core.initialised() && gather();
          return shutdown.requested() || stop || ready_cycle;
        },
        100ms);
    if (heartbeat.state() == msg::PROC_STARTING || heartbeat.state() == msg::PROC_READY) {
      const std::string m = missing();
      if (heartbeat.state() == msg::PROC_STARTING || !m.empty()) {
        heartbeat.set_state(m.empty() ? msg::PROC_READY : msg::PROC_STARTING, m.empty() ? "" : "waiting for" + m);
      }
    }
    heartbeat.tick(cycles, 0, errors, t_g);
    if (!ready_cycle || shutdown.requested() || stop) {
      continue;
    }
    heartbeat.set_state(msg::PROC_RUNNING);
    const Outputs out = core.step(t_g, in);
    in.imu_count = 0;
    in.altimeter.reset();
    in.velocimeter.reset();

    msg::ThrustCommand c;
    stamp(c.header(), t_g, ++cmd_seq);
    c.engine_on(out.command.engine_on);
    c.mode(msg::THRUST_THROTTLE);
    c.throttle(out.command.throttle);
    c.thrust_N(out.command.throttle * cfg.vehicle.max_thrust_N);
    c.u_thrust_I(to_array(out.command.u_thrust_I));
    msg::NavState n;
    stamp(n.header(), t_g, ++nav_seq);
    n.r_I_m(to_array(out.nav.r_I_m));
    n.v_I_mps(to_array(out.nav.v_I_mps));
    n.q_IB(to_array(out.nav.q_IB));
    n.mass_kg(out.nav.mass_kg);
    n.altitude_m(out.nav.altitude_m);
    n.cov_rv(out.nav.cov_rv);
    n.initialised(out.nav.initialised);
    msg::GuidanceStatus s;
    stamp(s.header(), t_g, ++status_seq);
    s.phase(to_msg(out.status.phase));
    s.altitude_m(out.status.altitude_m);
    s.speed_mps(out.status.speed_mps);
    s.alpha_deg(out.status.alpha_deg);
    s.thrust_to_mass_mps2(out.status.thrust_to_mass_mps2);
    s.thrust_scale(out.status.thrust_scale);
    s.range_to_site_m(out.status.range_to_site_m);
    s.crossing_angle_deg(out.status.crossing_angle_deg);
    s.wait_range_m(out.status.wait_range_m);
    s.time_to_go_s(out.status.time_to_go_s);
    s.predicted_gate_altitude_m(out.status.predicted_gate_altitude_m);
    s.site_lat_deg(out.status.site_lat_deg);
    s.site_lon_deg(out.status.site_lon_deg);
    s.armed(out.status.armed);
    s.descent_authorised(out.status.descent_authorised);
    s.safe_mode(out.status.safe_mode);
    s.rejected_samples(out.status.rejected_samples);
    s.imu_gaps(out.status.imu_gaps);
    s.rejected_commands(out.status.rejected_commands);
    s.altimeter_updates(out.status.altimeter_updates);
    s.velocimeter_updates(out.status.velocimeter_updates);
    s.rejected_innovations(out.status.rejected_innovations);
    s.message(out.status.message);
    // Status and navigation first: the command is what the plant waits for.
    bool ok = status_w.write(s);
    ok = nav_w.write(n) && ok;
    ok = cmd_w.write(c) && ok;
    if (!ok) {
      ++errors;
      spdlog::error("write refused at t = {} ns", t_g);
    }
    ++cycles;
    // Next cycle: the next multiple of the guidance period after the newest IMU sample used.
    const std::int64_t period = sched.guidance_period_ns();
    t_g = std::max(t_g + period, (imu_done_ns / period + 1) * period);
  }
  heartbeat.set_state(msg::PROC_STOPPING);
  cmd_w.wait_for_acks(5.0);
  nav_w.wait_for_acks(5.0);
  status_w.wait_for_acks(5.0);
  spdlog::info("guidance stopped: {} cycles, {} errors", cycles, errors);
  return kExitOk;
}

}  // namespace lunar::guidance
