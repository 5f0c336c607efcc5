#include "node/imu_node.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <map>

#include "lunar/common/applied.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/lockstep.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/imu/imu_core.hpp"

namespace lunar::imu {
namespace {

using namespace std::chrono_literals;

TruthInput to_core(const msg::TruthState& m) {
  TruthInput t;
  t.t_ns = m.header().sim_time_ns();
  t.interval_start_ns = m.interval_start_ns();
  t.r_I_m = vec_from_array(m.r_I_m());
  t.v_I_mps = vec_from_array(m.v_I_mps());
  t.q_IB = quat_from_array(m.q_IB());
  t.dv_B_mps = vec_from_array(m.dv_B_mps());
  t.dtheta_B_rad = vec_from_array(m.dtheta_B_rad());
  t.contact = m.contact();
  return t;
}

void stamp(msg::SampleHeader& h, std::int64_t t_ns, std::uint32_t seq) {
  h.sim_time_ns(t_ns);
  h.seq(seq);
  h.source("imu");
}

}  // namespace

int run_imu_node(const dds::ServiceOptions& opts) {
  const Scenario sc = load_scenario(opts.scenario_file);
  ImuCore core(Config{sc});
  // The sensors' configuration as the core holds it (a campaign checks each parameter it set).
  if (const std::string e = write_applied(opts.out_dir, "imu", core.applied_values()); !e.empty()) {
    spdlog::warn("applied parameters not written: {}", e);
  }

  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.domain_id), opts.profiles_file,
                                dds::participant_profile(opts, "lunar_participant"), "imu", -1, opts.security_dir});
  const std::string wprof = opts.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Reader<msg::TruthState> truth_r(participant, rprof, &waker);
  dds::Writer<msg::ImuSample> imu_w(participant, wprof, &waker);
  dds::Writer<msg::AltimeterSample> alt_w(participant, wprof, &waker);
  dds::Writer<msg::VelocimeterSample> vel_w(participant, wprof, &waker);
  dds::HeartbeatPublisher heartbeat(participant, "imu", &waker);
  dds::RunControl control(participant, opts.run_id, &waker);
  dds::Lockstep lockstep(waker, shutdown, control, heartbeat, dds::Lockstep::Role::kFollower);
  const auto missing = [&]() -> std::string {
    std::string m;
    if (truth_r.matched() < 1) m += " TruthState writer (plant)";
    // The plant reads the IMU only in real time (to count late samples); lockstep needs no
    // answer from the sensors, only guidance does.
    if (imu_w.matched() < (opts.realtime ? 3 : 2)) {
      m += opts.realtime ? " ImuSample readers (guidance, plant, monitor)" : " ImuSample readers (guidance, monitor)";
    }
    if (alt_w.matched() < 2) m += " AltimeterSample readers (guidance, monitor)";
    if (vel_w.matched() < 2) m += " VelocimeterSample readers (guidance, monitor)";
    if (control.matched() < 1) m += " BenchControl writer (bench)";
    return m;
  };

  std::uint32_t imu_seq = 0;
  std::uint32_t alt_seq = 0;
  std::uint32_t vel_seq = 0;
  std::atomic<std::uint64_t> steps{0};
  std::atomic<std::uint64_t> errors{0};
  std::atomic<std::int64_t> done_ns{-1};  // newest truth answered
  // Each truth sample is answered as it arrives, in the DDS receive thread (no hand-over to
  // this thread: one wake-up per sample less on the lockstep's critical path). The core is
  // touched only there; this thread reports health and watches for the end. A write that
  // blocks there on a full history (a reader 20000 samples behind) also holds up the
  // acknowledgements that would free it: it fails after the writer's max_blocking_time and the
  // run fails with "write refused". Answering in this thread instead was tried: no faster, and
  // beside a second bench one run of three crawled past its 150 s bound instead of failing
  // (tests/bench/README.md).
  const auto answer = [&](const msg::TruthState& m) {
    const std::int64_t t_ns = m.header().sim_time_ns();
    const std::uint64_t rejected_before = core.rejected_inputs();
    const Outputs out = core.step(t_ns, to_core(m));
    if (core.rejected_inputs() != rejected_before) {
      errors.fetch_add(1);
      spdlog::warn("rejected TruthState seq {} at t = {} ns (non-finite or out of sequence)", m.header().seq(), t_ns);
    }
    bool ok = true;
    // The altimeter and velocimeter before the IMU: in real time guidance runs its cycle as
    // soon as the IMU sample of its time is in, so the others of that time must be there first
    // (in lockstep it waits for every sample due, whatever the order).
    if (out.altimeter) {
      msg::AltimeterSample a;
      a.sensor("altimeter");
      stamp(a.header(), out.altimeter->t_ns, ++alt_seq);
      a.range_m(out.altimeter->range_m);
      a.beam_B(to_array(out.altimeter->beam_B));
      a.valid(out.altimeter->valid);
      a.status(out.altimeter->status);
      a.contact(out.altimeter->contact);
      ok = alt_w.write(a) && ok;
    }
    if (out.velocimeter) {
      msg::VelocimeterSample v;
      v.sensor("velocimeter");
      stamp(v.header(), out.velocimeter->t_ns, ++vel_seq);
      v.v_rel_B_mps(to_array(out.velocimeter->v_rel_B_mps));
      v.valid(out.velocimeter->valid);
      v.status(out.velocimeter->status);
      v.beam_los_mps(out.velocimeter->beam_los_mps);
      v.beam_valid_mask(out.velocimeter->beam_valid_mask);
      ok = vel_w.write(v) && ok;
    }
    if (out.imu) {
      msg::ImuSample s;
      s.sensor(sc.sensors.imu);
      stamp(s.header(), out.imu->t_ns, ++imu_seq);
      s.interval_ns(out.imu->interval_ns);
      s.dv_B_mps(to_array(out.imu->dv_B_mps));
      s.dtheta_B_rad(to_array(out.imu->dtheta_B_rad));
      s.compensated(out.imu->compensated);
      s.status(out.imu->status);
      ok = imu_w.write(s) && ok;
    }
    if (!ok) {
      errors.fetch_add(1);
      spdlog::error("write refused at t = {} ns", t_ns);
    }
    done_ns.store(std::max(done_ns.load(), t_ns));
    steps.fetch_add(1);
  };
  truth_r.wake_from(std::numeric_limits<std::int64_t>::max());  // wake this thread only for the end
  truth_r.set_handler(answer);
  if (lockstep.await_start(missing)) {
    heartbeat.set_state(msg::PROC_RUNNING);
  }
  const auto answered_the_end = [&] {
    const auto end = control.stop_at_ns();
    if (!end) {
      return false;
    }
    truth_r.wake_from(*end);  // STOP named the last instant: wake when its truth is answered
    return done_ns.load() >= *end;
  };
  while (!lockstep.finished(done_ns.load())) {
    lockstep.await(answered_the_end, 100ms);
    heartbeat.tick(steps.load(), 0, errors.load(), done_ns.load());
  }
  truth_r.set_handler({});
  heartbeat.set_state(msg::PROC_STOPPING);
  const int rc = lockstep.exit_code(dds::unacknowledged(dds::kAckTimeoutS, imu_w, alt_w, vel_w));
  spdlog::info("imu stopped: {} truth samples, {} errors", steps.load(), errors.load());
  return rc;
}

}  // namespace lunar::imu
