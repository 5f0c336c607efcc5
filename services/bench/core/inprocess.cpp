#include "lunar/bench/inprocess.hpp"

#include "lunar/common/schedule.hpp"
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

}  // namespace

InprocessResult run_inprocess(const Scenario& sc, void (*progress)(const plant::Truth&, void*), void* user,
                              std::uint64_t progress_every) {
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  guidance::GuidanceCore gnc(guidance::Config{sc});
  const Schedule sched(sc.rates);

  guidance::Inputs gin;
  plant::Command cmd;
  cmd.u_thrust_I = plant.truth().q_IB * Vec3::UnitX();
  InprocessResult r;
  sensors.step(0, to_imu(plant.truth()));
  while (true) {
    const std::int64_t t = plant.truth().t_ns;
    if (sched.guidance_due(t)) {
      const guidance::Outputs out = gnc.step(t, gin);
      gin.imu_count = 0;
      gin.altimeter.reset();
      gin.velocimeter.reset();
      cmd.engine_on = out.command.engine_on;
      cmd.throttle = out.command.throttle;
      cmd.u_thrust_I = out.command.u_thrust_I;
    }
    const plant::Truth& truth = plant.step(t + sched.bus_step_ns(), cmd);
    ++r.steps;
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
      gin.altimeter =
          guidance::AltimeterInput{so.altimeter->t_ns, so.altimeter->range_m, so.altimeter->valid, so.altimeter->contact};
    }
    if (so.velocimeter) {
      gin.velocimeter = guidance::VelocimeterInput{so.velocimeter->t_ns, so.velocimeter->v_rel_B_mps, so.velocimeter->valid};
    }
  }
  r.sim_time_s = ns_to_s(plant.truth().t_ns);
  r.touchdown = plant.end();
  r.final_truth = plant.truth();
  return r;
}

}  // namespace lunar::bench
