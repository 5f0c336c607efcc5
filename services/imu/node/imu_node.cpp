#include "node/imu_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "lunar/common/errors.hpp"
#include "lunar/dds/endpoints.hpp"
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

  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.domain_id), opts.profiles_file, "lunar_participant", "imu"});
  const std::string wprof = opts.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Reader<msg::TruthState> truth_r(participant, rprof, &waker);
  dds::Reader<msg::SimClock> clock_r(participant, rprof, &waker);
  dds::Reader<msg::BenchControl> control_r(participant, "lunar_control_reader", &waker);
  dds::Writer<msg::ImuSample> imu_w(participant, wprof, &waker);
  dds::Writer<msg::AltimeterSample> alt_w(participant, wprof, &waker);
  dds::Writer<msg::VelocimeterSample> vel_w(participant, wprof, &waker);
  dds::HeartbeatPublisher heartbeat(participant, "imu", &waker);

  bool stop = false;
  std::vector<msg::BenchControl> controls;
  const auto poll_control = [&] {
    controls.clear();
    control_r.take_all(controls);
    for (const auto& c : controls) {
      if ((opts.run_id == 0 || c.run_id() == opts.run_id) && c.command() == msg::CMD_STOP) {
        stop = true;
      }
    }
  };
  const auto missing = [&]() -> std::string {
    std::string m;
    if (truth_r.matched() < 1) m += " TruthState writer (plant)";
    if (imu_w.matched() < 3) m += " ImuSample readers (guidance, plant, monitor)";
    if (alt_w.matched() < 2) m += " AltimeterSample readers (guidance, monitor)";
    if (vel_w.matched() < 2) m += " VelocimeterSample readers (guidance, monitor)";
    if (control_r.matched() < 1) m += " BenchControl writer (bench)";
    return m;
  };

  std::uint32_t imu_seq = 0;
  std::uint32_t alt_seq = 0;
  std::uint32_t vel_seq = 0;
  std::uint64_t steps = 0;
  std::uint64_t errors = 0;
  std::vector<msg::TruthState> truths;
  std::vector<msg::SimClock> clocks;
  while (!shutdown.requested() && !stop) {
    waker.wait_for([&] { return shutdown.requested() || truth_r.queued() > 0 || control_r.queued() > 0; }, 100ms);
    poll_control();
    if (heartbeat.state() != msg::PROC_RUNNING) {
      const std::string m = missing();
      heartbeat.set_state(m.empty() ? msg::PROC_READY : msg::PROC_STARTING, m.empty() ? "" : "waiting for" + m);
    }
    clocks.clear();
    clock_r.take_all(clocks);
    truths.clear();
    truth_r.take_all(truths);
    for (const auto& m : truths) {
      heartbeat.set_state(msg::PROC_RUNNING);
      const std::int64_t t_ns = m.header().sim_time_ns();
      const std::uint64_t rejected_before = core.rejected_inputs();
      const Outputs out = core.step(t_ns, to_core(m));
      if (core.rejected_inputs() != rejected_before) {
        ++errors;
        spdlog::warn("rejected TruthState seq {} at t = {} ns (non-finite or out of sequence)", m.header().seq(), t_ns);
      }
      bool ok = true;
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
        ++errors;
        spdlog::error("write refused at t = {} ns", t_ns);
      }
      ++steps;
    }
    heartbeat.tick(steps, 0, errors, truths.empty() ? 0 : truths.back().header().sim_time_ns());
  }
  heartbeat.set_state(msg::PROC_STOPPING);
  imu_w.wait_for_acks(5.0);
  alt_w.wait_for_acks(5.0);
  vel_w.wait_for_acks(5.0);
  spdlog::info("imu stopped: {} truth samples, {} errors", steps, errors);
  return kExitOk;
}

}  // namespace lunar::imu
