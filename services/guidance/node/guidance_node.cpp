#include "node/guidance_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <utility>

#include "lunar/common/applied_file.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/lockstep.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/guidance/flight_config.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/guidance/intake.hpp"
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
  // The flight configuration as the core holds it (a campaign checks each parameter it set).
  if (const std::string e = write_applied(opts.out_dir, "guidance", flight_values(core.config())); !e.empty()) {
    spdlog::warn("applied parameters not written: {}", e);
  }
  const FlightSchedule sched{cfg.rates};

  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.domain_id), opts.profiles_file,
                                dds::participant_profile(opts, "lunar_participant"), "guidance", -1,
                                opts.security_dir});
  const std::string wprof = opts.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Reader<msg::ImuSample> imu_r(participant, rprof, &waker);
  dds::Reader<msg::AltimeterSample> alt_r(participant, rprof, &waker);
  dds::Reader<msg::VelocimeterSample> vel_r(participant, rprof, &waker);
  dds::Reader<msg::HandoverState> handover_r(participant, "lunar_control_reader", &waker);
  dds::Writer<msg::ThrustCommand> cmd_w(participant, wprof, &waker);
  dds::Writer<msg::NavState> nav_w(participant, wprof, &waker);
  dds::Writer<msg::GuidanceStatus> status_w(participant, wprof, &waker);
  dds::ProgressWriter<msg::GuidanceStatus> progress_w(participant, dds::kStatusProgressTopic, &waker);
  dds::HeartbeatPublisher heartbeat(participant, "guidance", &waker);

  std::uint64_t errors = 0;
  // Operator commands (every time-tagged command is sent before START, so all are queued by the
  // first cycle).
  dds::RunControl control(participant, opts.run_id, &waker, [&](const msg::BenchControl& c) {
    OperatorCommand oc;
    if (to_core(c, oc) != ControlKind::kCommand) {
      ++errors;
      return;
    }
    if (!core.enqueue(oc)) {
      spdlog::warn("operator command {} at t = {} ns rejected (queue full or bad site)", static_cast<int>(c.command()),
                   oc.t_ns);
    } else {
      spdlog::info("operator command {} queued for t = {} ns", static_cast<int>(c.command()), oc.t_ns);
    }
  });
  dds::Lockstep lockstep(waker, shutdown, control, heartbeat, dds::Lockstep::Role::kFollower);
  std::vector<msg::HandoverState> handovers;
  const auto poll_handover = [&] {
    if (handover_r.queued() == 0) {
      return;
    }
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
  const auto missing = [&]() -> std::string {
    std::string m;
    if (imu_r.matched() < 1) m += " ImuSample writer (imu)";
    if (alt_r.matched() < 1) m += " AltimeterSample writer (imu)";
    if (vel_r.matched() < 1) m += " VelocimeterSample writer (imu)";
    if (cmd_w.matched() < 2) m += " ThrustCommand readers (plant, monitor)";
    if (nav_w.matched() < 1) m += " NavState reader (monitor)";
    if (status_w.matched() < 1) m += " GuidanceStatus reader (monitor)";
    if (control.matched() < 1) m += " BenchControl writer (bench)";
    if (handover_r.matched() < 1) m += " HandoverState writer (bench)";
    return m;
  };

  Inputs in;
  std::int64_t t_g = 0;           // next guidance cycle
  std::int64_t imu_done_ns = -1;  // newest IMU stamp taken into a cycle (-1: none yet)
  std::int64_t newest_alt_ns = -1;
  std::int64_t newest_vel_ns = -1;
  std::uint32_t cmd_seq = 0;
  std::uint32_t nav_seq = 0;
  std::uint32_t status_seq = 0;
  std::uint64_t cycles = 0;
  msg::GuidancePhase progress_phase = msg::PHASE_COAST;  // the progress topic's: every change goes out
  msg::ImuSample imu_msg;
  msg::AltimeterSample alt_msg;
  msg::VelocimeterSample vel_msg;

  // A sample taken off its queue for no cycle (intake.hpp): counted by the core, the first logged.
  std::uint64_t rejected_intake = 0;
  const auto reject = [&](const char* topic, std::int64_t t_sample_ns, SampleIntake why) {
    core.reject_sample();
    if (++rejected_intake <= 10) {
      spdlog::warn(
          "{} stamped t = {} ns rejected at the cycle of t = {} ns: {}{}", topic, t_sample_ns, t_g,
          why == SampleIntake::kRejectFuture ? "more than 1 s ahead of the cycle" : "not after the newest sample taken",
          rejected_intake == 10 ? " (further rejections are counted, not logged)" : "");
    }
  };
  // What the intake does with a queue's head. In real time a lead is no fault: a flight computer
  // behind its sensors runs its cycles until it caught up (and best-effort queues may have lost
  // samples on the way), so a sample far ahead waits; in lockstep it can never be taken.
  const auto intake = [&](std::int64_t ts, std::int64_t newest) {
    const SampleIntake v = classify_sample(ts, t_g, newest);
    return opts.realtime && v == SampleIntake::kRejectFuture ? SampleIntake::kLater : v;
  };
  // Moves the samples of one sensor's queue stamped <= t_g into the cycle (take(ts) with the
  // sample in msg); a sample that can never be taken leaves the head of its queue, rejected.
  const auto drain = [&](auto& reader, auto& msg, std::int64_t& newest_ns, const char* topic, const auto& take) {
    while (reader.peek(msg)) {
      const std::int64_t ts = msg.header().sim_time_ns();
      const SampleIntake v = intake(ts, newest_ns);
      if (v == SampleIntake::kLater) {
        break;
      }
      reader.pop(msg);
      if (v != SampleIntake::kTake) {
        reject(topic, ts, v);
        continue;
      }
      take(ts);
      newest_ns = ts;
    }
  };
  // Every sensor's samples for the cycle; true when the cycle may run.
  const auto gather = [&]() -> bool {
    drain(imu_r, imu_msg, imu_done_ns, "ImuSample", [&](std::int64_t) {
      if (in.imu_count < kMaxImuPerCycle) {
        in.imu[in.imu_count++] = to_core(imu_msg);
      } else {
        ++errors;
      }
    });
    drain(alt_r, alt_msg, newest_alt_ns, "AltimeterSample", [&](std::int64_t ts) {
      in.altimeter = AltimeterInput{ts, alt_msg.range_m(), alt_msg.valid(), alt_msg.contact()};
    });
    drain(vel_r, vel_msg, newest_vel_ns, "VelocimeterSample", [&](std::int64_t ts) {
      in.velocimeter = VelocimeterInput{ts, vec_from_array(vel_msg.v_rel_B_mps()), vel_msg.valid()};
    });
    const bool imu_ok = !sched.imu_due(t_g) || imu_done_ns >= t_g;
    if (opts.realtime) {
      // Real time: run once the IMU reached the cycle time (or went past it: a lost sample).
      return imu_ok || (imu_r.peek(imu_msg) && imu_msg.header().sim_time_ns() > t_g);
    }
    return imu_ok && (!sched.altimeter_due(t_g) || newest_alt_ns >= t_g) &&
           (!sched.velocimeter_due(t_g) || newest_vel_ns >= t_g);
  };

  if (lockstep.await_start(missing)) {
    heartbeat.set_state(msg::PROC_RUNNING);
  }
  // A cycle runs once every sample due up to its time is in; the sensors' other samples wake
  // nothing (the readers wake only from t_g on).
  while (!lockstep.finished(t_g - 1)) {
    imu_r.wake_from(t_g);
    alt_r.wake_from(t_g);
    vel_r.wake_from(t_g);
    bool ready_cycle = false;
    lockstep.await(
        [&] {
          poll_handover();
          // No cycle before the handover: the navigation starts from the ground's state.
          ready_cycle = core.initialised() && gather();
          return ready_cycle;
        },
        100ms);
    heartbeat.tick(cycles, 0, errors, t_g);
    if (!ready_cycle || shutdown.requested()) {
      continue;
    }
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
    // The command first: it is what the plant waits for (the lockstep's critical path).
    bool ok = cmd_w.write(c);
    ok = status_w.write(s) && ok;
    ok = nav_w.write(n) && ok;
    progress_w.offer(s, std::exchange(progress_phase, s.phase()) != s.phase());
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
  const int rc = lockstep.exit_code(dds::unacknowledged(dds::kAckTimeoutS, cmd_w, nav_w, status_w));
  spdlog::info("guidance stopped: {} cycles, {} errors", cycles, errors);
  return rc;
}

}  // namespace lunar::guidance
