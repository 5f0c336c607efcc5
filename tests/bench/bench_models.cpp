// Cost of the truth and sensor models (JSON, medians of repeated runs in this one process):
// one plant bus step (5 substeps of RK4 with thrust and attitude), and one IMU sample with the
// STIM300 error model (plus the ideal sample, the baseline).
// usage: bench_models [repetitions=9]
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "lunar/imu/error_model.hpp"
#include "lunar/imu/imu_core.hpp"
#include "lunar/plant/plant_core.hpp"

namespace {

template <class F>
double median_ns(F&& run_batch, int batch, int reps) {
  std::vector<double> v;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    run_batch();
    v.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / batch);
  }
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 9;
  lunar::Scenario sc;
  sc.duration_ns = 1'000'000LL * 1'000'000'000LL;
  lunar::plant::PlantCore plant(lunar::plant::Config{sc});
  lunar::plant::Command cmd;
  cmd.engine_on = true;
  cmd.throttle = 0.5;
  std::int64_t t = 0;
  const int steps = 20000;
  volatile double sink = 0.0;
  const double plant_ns = median_ns(
      [&] {
        for (int i = 0; i < steps; ++i) {
          cmd.u_thrust_I = -plant.truth().v_rel_I_mps.normalized();
          t += sc.rates.bus_step_ns;
          sink = plant.step(t, cmd).altitude_m;
        }
      },
      steps, reps);
  lunar::imu::ImuErrorModel stim(lunar::imu::imu_spec("stim300"), 1);
  lunar::imu::ImuErrorModel ideal(lunar::imu::imu_spec("ideal"), 1);
  lunar::Vec3 dv;
  lunar::Vec3 dth;
  std::uint32_t status = 0;
  const int samples = 200000;
  const double stim_ns = median_ns(
      [&] {
        for (int i = 0; i < samples; ++i) {
          stim.apply(0.005, lunar::Vec3(0.008, 0, 0), lunar::Vec3(1e-5, 0, 0), dv, dth, status);
          sink = dv.x();
        }
      },
      samples, reps);
  const double ideal_ns = median_ns(
      [&] {
        for (int i = 0; i < samples; ++i) {
          ideal.apply(0.005, lunar::Vec3(0.008, 0, 0), lunar::Vec3(1e-5, 0, 0), dv, dth, status);
          sink = dv.x();
        }
      },
      samples, reps);
  nlohmann::json j;
  j["benchmark"] = "models";
  j["repetitions"] = reps;
  j["plant_bus_step_ns"] = plant_ns;
  j["plant_substeps_per_bus_step"] = sc.rates.bus_step_ns / sc.rates.plant_substep_ns;
  j["plant_substep_ns"] =
      plant_ns * static_cast<double>(sc.rates.plant_substep_ns) / static_cast<double>(sc.rates.bus_step_ns);
  j["imu_sample_stim300_ns"] = stim_ns;
  j["imu_sample_ideal_ns"] = ideal_ns;
  std::cout << j.dump(2) << "\n";
  (void)sink;
  return 0;
}
