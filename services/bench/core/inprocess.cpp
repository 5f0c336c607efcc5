#include "lunar/bench/inprocess.hpp"

#include "lunar/bench/flight.hpp"
#include "lunar/common/schedule.hpp"
#include "lunar/guidance/flight_config.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/imu/imu_core.hpp"

namespace lunar::bench {
namespace {

imu::TruthInput to_imu(const plant::Truth& t) {
  imu::TruthInput in;
  in.t_ns = t.t_ns;
  in.interval_start_ns = t.interval_start_ns;
  in.r_I_m = t.r_I_m;
  in.v_I_mps = t.v_I_mps;
  in.q_IB = t.q_IB;
  in.dv_B_mps = t.dv_B_mps;
  in.dtheta_B_rad = t.dtheta_B_rad;
  in.contact = t.contact;
  return in;
}

InprocessResult run_loop(const Scenario& sc, const guidance::Config& flight, FlightComputer& gnc,
                         void (*progress)(const plant::Truth&, void*), void* user, std::uint64_t progress_every,
                         std::ostream* trace, TrajectoryRecorder* trajectory, GuidanceHook* hook);

}  // namespace

InprocessResult run_inprocess(const Scenario& sc, void (*progress)(const plant::Truth&, void*), void* user,
                              std::uint64_t progress_every, std::ostream* trace, TrajectoryRecorder* trajectory,
                              GuidanceHook* hook) {
  return run_inprocess(sc, load_flight_for(sc), progress, user, progress_every, trace, trajectory, hook);
}

InprocessResult run_inprocess(const Scenario& sc, const guidance::Config& flight,
                              void (*progress)(const plant::Truth&, void*), void* user, std::uint64_t progress_every,
                              std::ostream* trace, TrajectoryRecorder* trajectory, GuidanceHook* hook) {
  /// The guidance core called directly.
  class Direct final : public FlightComputer {
   public:
    explicit Direct(const guidance::Config& c) : core(c) {}
    void handover(const guidance::Handover& h) override { core.handover(h); }
    void enqueue(const guidance::OperatorCommand& c) override { core.enqueue(c); }
    guidance::Outputs step(std::int64_t t_ns, const guidance::Inputs& in) override { return core.step(t_ns, in); }
    guidance::GuidanceCore core;
  } direct(flight);
  return run_loop(sc, flight, direct, progress, user, progress_every, trace, trajectory, hook);
}

InprocessResult run_inprocess(const Scenario& sc, const guidance::Config& flight, FlightComputer& computer,
                              std::ostream* trace) {
  return run_loop(sc, flight, computer, nullptr, nullptr, 1000, trace, nullptr, nullptr);
}

namespace {

InprocessResult run_loop(const Scenario& sc, const guidance::Config& flight, FlightComputer& gnc,
                         void (*progress)(const plant::Truth&, void*), void* user, std::uint64_t progress_every,
                         std::ostream* trace, TrajectoryRecorder* trajectory, GuidanceHook* hook) {
  check_flight_agrees(sc, flight, sc.flight_file);
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  const Schedule sched(sc.rates);
  GuidanceHook no_hook;
  GuidanceHook& h = hook != nullptr ? *hook : no_hook;
  const guidance::Handover handover = make_handover(sc);
  h.before_call();
  gnc.handover(handover);  // as lunar-bench sends it before START
  h.after_enqueue();
  for (const guidance::OperatorCommand& c : timeline_commands(sc)) {
    h.before_call();
    gnc.enqueue(c);  // the scripted timeline, time-tagged, as lunar-bench sends it
    h.after_enqueue();
  }

  guidance::Inputs gin;
  plant::Command cmd;
  cmd.u_thrust_I = plant.truth().q_IB * Vec3::UnitX();
  InprocessResult r;
  bool in_safe_mode = false;
  r.applied["plant"] = plant.applied_values();
  r.applied["imu"] = sensors.applied_values();
  r.applied["guidance"] = guidance::flight_values(flight);
  sensors.step(0, to_imu(plant.truth()));
  if (trajectory != nullptr) {
    trajectory->add(plant.truth().t_ns, plant.truth().r_I_m, plant.truth().v_I_mps);
  }
  if (trace != nullptr) {
    *trace
        << "t_s,phase,altitude_m,speed_mps,v_down_mps,nav_altitude_m,nav_speed_mps,range_to_site_m,alpha_deg,psi_deg,"
           "N_mps2,thrust_scale,lateral_mps2,throttle,time_to_go_s,gate_altitude_m,wait_range_m,propellant_kg,"
           "altimeter_updates,"
           "velocimeter_updates,rejected_innovations,message\n";
  }
  std::int64_t next_trace_ns = 0;
  guidance::Phase last_phase = guidance::Phase::kCoast;
  while (true) {
    const std::int64_t t = plant.truth().t_ns;
    if (sched.guidance_due(t)) {
      h.before_call();
      const guidance::Outputs out = gnc.step(t, gin);
      h.after_step(out);
      r.guidance_aborted = r.guidance_aborted || out.status.phase == guidance::Phase::kAbort;
      if (out.status.safe_mode && !in_safe_mode) {
        ++r.safe_mode_entries;
      }
      in_safe_mode = out.status.safe_mode;
      gin.imu_count = 0;
      gin.altimeter.reset();
      gin.velocimeter.reset();
      cmd.engine_on = out.command.engine_on;
      cmd.throttle = out.command.throttle;
      cmd.u_thrust_I = out.command.u_thrust_I;
      if (trace != nullptr && (t >= next_trace_ns || out.status.phase != last_phase)) {
        const plant::Truth& tr = plant.truth();
        const Vec3 up = tr.r_I_m.normalized();
        *trace << ns_to_s(t) << ',' << guidance::phase_name(out.status.phase) << ',' << tr.altitude_m << ','
               << tr.v_rel_I_mps.norm() << ',' << -tr.v_rel_I_mps.dot(up) << ',' << out.status.altitude_m << ','
               << out.status.speed_mps << ',' << out.status.range_to_site_m << ',' << out.status.alpha_deg << ','
               << out.status.crossing_angle_deg << ',' << out.status.thrust_to_mass_mps2 << ','
               << out.status.thrust_scale << ',' << out.status.lateral_accel_mps2 << ',' << out.command.throttle << ','
               << out.status.time_to_go_s << ',' << out.status.predicted_gate_altitude_m << ','
               << out.status.wait_range_m << ',' << tr.propellant_kg << ',' << out.status.altimeter_updates << ','
               << out.status.velocimeter_updates << ',' << out.status.rejected_innovations << ",\""
               << out.status.message << "\"\n";
        next_trace_ns = (t / 1'000'000'000 + 1) * 1'000'000'000;
        last_phase = out.status.phase;
      }
    }
    const plant::Truth& truth = plant.step(t + sched.bus_step_ns(), cmd);
    ++r.steps;
    if (trajectory != nullptr) {
      trajectory->add(truth.t_ns, truth.r_I_m, truth.v_I_mps);
    }
    if (progress != nullptr && r.steps % progress_every == 0) {
      progress(truth, user);
    }
    if (plant.end()) {
      break;
    }
    const imu::Outputs so = sensors.step(truth.t_ns, to_imu(truth));
    if (so.imu && gin.imu_count < guidance::kMaxImuPerCycle) {
      const auto& s = *so.imu;
      gin.imu[gin.imu_count++] = guidance::ImuInput{s.t_ns, s.interval_ns, s.dv_B_mps, s.dtheta_B_rad, s.status};
    }
    if (so.altimeter) {
      gin.altimeter = guidance::AltimeterInput{so.altimeter->t_ns, so.altimeter->range_m, so.altimeter->valid,
                                               so.altimeter->contact};
    }
    if (so.velocimeter) {
      gin.velocimeter =
          guidance::VelocimeterInput{so.velocimeter->t_ns, so.velocimeter->v_rel_B_mps, so.velocimeter->valid};
    }
  }
  r.sim_time_s = ns_to_s(plant.truth().t_ns);
  r.touchdown = plant.end();
  r.final_truth = plant.truth();
  return r;
}

}  // namespace

}  // namespace lunar::bench
