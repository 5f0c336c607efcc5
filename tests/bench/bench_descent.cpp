// Speed of the descent library, all measured side by side in this one run; prints JSON.
//  - end state (alpha -> 0: time, altitude loss, downrange, cross range) with each method;
//  - a full trajectory of 90 samples (alpha = 90, 89, ..., 1 deg) with each method;
//  - the ratios numerical / closed form (target: end state >= 300x).
// numerical runs at rtol 1e-10 and stops at 1e-3 m/s, as the issue specifies.
// usage: bench_descent [repetitions=15]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "lunar/descent/descent.hpp"
#include "lunar/descent/targeting.hpp"

namespace {

using namespace lunar::descent;
constexpr double kDeg = std::numbers::pi / 180.0;

volatile double g_sink = 0.0;  // keeps results alive

/// Median over reps of the mean time of one call [s], each rep timing enough calls for >= 20 ms.
double median_time(const std::function<void()>& f, int reps) {
  int n = 1;
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt > 0.02) break;
    n *= 2;
  }
  std::vector<double> v;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f();
    v.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n);
  }
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 15;
  Params p;  // the paper's Table 1
  p.psi_rad = 5 * kDeg;
  std::vector<double> alphas;
  for (int k = 90; k >= 1; --k) alphas.push_back(k * kDeg);
  std::vector<Point> out(alphas.size());

  const TauSolution conventional(p, 1.0);
  const TauSolution advanced(p, 2.0);
  const LambertSolution lambert(p);

  nlohmann::json j;
  j["benchmark"] = "descent";
  j["repetitions"] = reps;
  j["unit"] = "seconds per call, median";
  auto& end = j["end_state_s"];
  end["numerical"] = median_time(
      [&] {
        Point e;
        numerical(p, {}, {}, &e, 1e-10, 1e-3);
        g_sink = e.t_s;
      },
      reps);
  end["lambert"] = median_time([&] { g_sink = lambert.at(0.0).t_s; }, reps);
  end["conventional"] = median_time([&] { g_sink = conventional.at(0.0).t_s; }, reps);
  end["advanced_tau2"] = median_time([&] { g_sink = advanced.at(0.0).t_s; }, reps);
  end["advanced_tau2_with_setup"] = median_time([&] { g_sink = TauSolution(p, 2.0).at(0.0).t_s; }, reps);
  auto& traj = j["trajectory_90_s"];
  traj["numerical"] = median_time(
      [&] {
        Point e;
        numerical(p, alphas, out, &e, 1e-10, 1e-3);
        g_sink = e.t_s;
      },
      reps);
  traj["lambert"] = median_time(
      [&] {
        lambert.trajectory(alphas, out);
        g_sink = out[45].t_s;
      },
      reps);
  traj["conventional"] = median_time(
      [&] {
        for (std::size_t i = 0; i < alphas.size(); ++i) out[i] = conventional.at(alphas[i]);
        g_sink = out[45].t_s;
      },
      reps);
  traj["advanced_tau2"] = median_time(
      [&] {
        for (std::size_t i = 0; i < alphas.size(); ++i) out[i] = advanced.at(alphas[i]);
        g_sink = out[45].t_s;
      },
      reps);
  const double num_end = end["numerical"];
  const double num_traj = traj["numerical"];
  j["ratio_numerical_over_advanced_end_state"] = num_end / end["advanced_tau2"].get<double>();
  j["ratio_numerical_over_advanced_end_state_with_setup"] = num_end / end["advanced_tau2_with_setup"].get<double>();
  j["ratio_numerical_over_conventional_end_state"] = num_end / end["conventional"].get<double>();
  j["ratio_numerical_over_advanced_trajectory_90"] = num_traj / traj["advanced_tau2"].get<double>();
  j["ratio_numerical_over_lambert_end_state"] = num_end / end["lambert"].get<double>();
  j["target_end_state_ratio_min"] = 300;
  // One targeting decision over the 50 x 20 candidate matrix (100 km, circular speed, 500 km out).
  TargetingInput tin;
  tin.range_m = 500e3;
  TargetingConfig tcfg;
  tcfg.n_thrust = 50;
  tcfg.n_pitch = 20;
  TargetingResult tr;
  j["targeting_decision_s"] = median_time(
      [&] {
        tr = target(tin, tcfg);
        g_sink = tr.N_mps2;
      },
      reps);
  j["targeting_matrix"] = "50 N x 20 final pitch";
  j["targeting_numerical_evaluations"] = tr.numerical_evaluations;
  j["targeting_verdict"] = verdict_name(tr.verdict);
  j["target_targeting_decision_max_s"] = 1e-3;
  std::cout << j.dump(2) << "\n";
  return 0;
}
