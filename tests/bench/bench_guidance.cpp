// Cost of one guidance step (JSON): the flight computer's GuidanceCore::step in closed loop on the
// nominal scenario, plant and sensors in this process (their time is not counted), with the
// analytical predictor (advanced tau solution, calibrated against the numerical one every
// predictor_calibration_s) and with the numerical predictor (Odeint every evaluation). Medians
// and percentiles over the cycles of each phase, both predictors measured side by side in one run.
// usage: bench_guidance SCENARIO.yaml [braking_seconds=200]
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lunar/common/schedule.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/imu/imu_core.hpp"
#include "lunar/plant/plant_core.hpp"

namespace {

using namespace lunar;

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

nlohmann::json stats(std::vector<double> v) {
  if (v.empty()) {
    return nullptr;
  }
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  return {{"cycles", v.size()}, {"median_ns", at(0.5)}, {"p90_ns", at(0.9)}, {"max_ns", v.back()}};
}

nlohmann::json run(Scenario sc, const std::string& predictor, double seconds) {
  sc.guidance.predictor = predictor;
  sc.duration_ns = s_to_ns(seconds);
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  guidance::GuidanceCore gnc(guidance::Config{sc});
  for (const auto& c : guidance::timeline_commands(sc)) {
    gnc.enqueue(c);
  }
  const Schedule sched(sc.rates);
  guidance::Inputs gin;
  plant::Command cmd;
  cmd.u_thrust_I = plant.truth().q_IB * Vec3::UnitX();
  std::map<std::string, std::vector<double>> by_phase;
  sensors.step(0, to_imu(plant.truth()));
  while (true) {
    const std::int64_t t = plant.truth().t_ns;
    if (sched.guidance_due(t)) {
      const auto t0 = std::chrono::steady_clock::now();
      const guidance::Outputs out = gnc.step(t, gin);
      const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
      by_phase[guidance::phase_name(out.status.phase)].push_back(ns);
      gin.imu_count = 0;
      gin.altimeter.reset();
      gin.velocimeter.reset();
      cmd.engine_on = out.command.engine_on;
      cmd.throttle = out.command.throttle;
      cmd.u_thrust_I = out.command.u_thrust_I;
    }
    const plant::Truth& truth = plant.step(t + sched.bus_step_ns(), cmd);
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
  nlohmann::json j;
  for (auto& [phase, v] : by_phase) {
    j[phase] = stats(v);
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_guidance SCENARIO.yaml [seconds=200]\n";
    return 2;
  }
  const Scenario sc = load_scenario(argv[1]);
  const double seconds = argc > 2 ? std::atof(argv[2]) : 200.0;
  nlohmann::json j;
  j["benchmark"] = "guidance_step";
  j["scenario"] = sc.name;
  j["sim_seconds"] = seconds;
  j["analytical"] = run(sc, "analytical", seconds);
  j["numerical"] = run(sc, "numerical", seconds);
  const auto& a = j["analytical"]["braking"];
  const auto& n = j["numerical"]["braking"];
  if (!a.is_null() && !n.is_null()) {
    j["braking_step_ratio_numerical_over_analytical"] = n["median_ns"].get<double>() / a["median_ns"].get<double>();
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}
