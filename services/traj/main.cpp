// lunar-traj: offline reference trajectories of the seed paper (solve, compare).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "figures.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/descent/descent.hpp"
#include "lunar/descent/targeting.hpp"

namespace {

using lunar::descent::Method;
using lunar::descent::Params;
using lunar::descent::Point;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Options {
  std::string method = "numerical";
  double tau = 2.0;
  double N = 4.0;
  double g = 1.623;
  double u0 = 1688.0;
  double alpha0_deg = 90.0;
  double y0_m = 100000.0;
  double psi_deg = 0.0;
  double radius_m = 1737400.0;
  double step_deg = 1.0;
  std::string gravity = "constant";
  std::string format = "csv";
};

[[noreturn]] void bad(const std::string& option, const std::string& value, const std::string& bound) {
  std::cerr << "lunar-traj: " << option << " = " << value << ": " << bound << "\n";
  std::exit(lunar::kExitBadInput);
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

void add_common(CLI::App* app, Options& o, bool with_method) {
  if (with_method) {
    app->add_option("--method", o.method, "numerical | lambert | conventional | advanced");
  }
  app->add_option("--tau", o.tau, "advanced solution's tau (integer: closed form)");
  app->add_option("--N", o.N, "thrust/mass [m/s^2]");
  app->add_option("--g", o.g, "lunar gravity [m/s^2]");
  app->add_option("--u0", o.u0, "initial speed [m/s]");
  app->add_option("--alpha0-deg", o.alpha0_deg, "initial velocity pitch angle [deg]");
  app->add_option("--y0-m", o.y0_m, "initial altitude [m]");
  app->add_option("--psi-deg", o.psi_deg, "crossing angle [deg]");
  app->add_option("--radius-m", o.radius_m, "lunar radius [m]");
  app->add_option("--alpha-step-deg", o.step_deg, "pitch-angle step of the rows [deg]");
  app->add_option("--gravity", o.gravity, "numerical solution's gravity: constant | central");
  app->add_option("--format", o.format, "csv | json");
}

Params to_params(const Options& o) {
  if (!(o.g > 0.0) || !std::isfinite(o.g)) bad("--g", num(o.g), "must be > 0");
  if (!(o.N > o.g) || !std::isfinite(o.N))
    bad("--N", num(o.N), "must be > --g (" + num(o.g) + "): otherwise the turn never ends");
  if (!(o.u0 > 0.0) || !std::isfinite(o.u0)) bad("--u0", num(o.u0), "must be > 0");
  if (!(o.alpha0_deg > 0.0 && o.alpha0_deg < 180.0)) bad("--alpha0-deg", num(o.alpha0_deg), "must be in (0, 180)");
  if (!(o.y0_m >= 0.0) || !std::isfinite(o.y0_m)) bad("--y0-m", num(o.y0_m), "must be >= 0");
  if (!(std::fabs(o.psi_deg) < 90.0)) bad("--psi-deg", num(o.psi_deg), "must be in (-90, 90)");
  if (!(o.radius_m > 0.0) || !std::isfinite(o.radius_m)) bad("--radius-m", num(o.radius_m), "must be > 0");
  if (!(o.step_deg > 0.0 && o.step_deg <= 90.0)) bad("--alpha-step-deg", num(o.step_deg), "must be in (0, 90]");
  if (!(o.tau >= 1.0 && o.tau <= 1000.0)) bad("--tau", num(o.tau), "must be in [1, 1000]");
  if (o.gravity != "constant" && o.gravity != "central") bad("--gravity", o.gravity, "must be constant or central");
  if (o.format != "csv" && o.format != "json") bad("--format", o.format, "must be csv or json");
  Params p;
  p.g_mps2 = o.g;
  p.N_mps2 = o.N;
  p.u0_mps = o.u0;
  p.alpha0_rad = o.alpha0_deg * kDeg;
  p.y0_m = o.y0_m;
  p.psi_rad = o.psi_deg * kDeg;
  p.radius_m = o.radius_m;
  p.gravity = o.gravity == "central" ? lunar::descent::Gravity::kCentral : lunar::descent::Gravity::kConstant;
  return p;
}

Method to_method(const std::string& m) {
  if (m == "numerical") return Method::kNumerical;
  if (m == "lambert") return Method::kLambert;
  if (m == "conventional") return Method::kConventional;
  if (m == "advanced") return Method::kAdvanced;
  bad("--method", m, "must be numerical, lambert, conventional or advanced");
}

/// The rows: alpha0, alpha0 - step, ... (last above 0), then the alpha -> 0 limit.
std::vector<double> row_alphas(const Options& o) {
  std::vector<double> a;
  for (int k = 0;; ++k) {
    const double deg = o.alpha0_deg - k * o.step_deg;
    if (deg <= 1e-9) break;
    a.push_back(deg * kDeg);
  }
  return a;
}

std::vector<Point> solve(Method m, const Params& p, const Options& o, const std::vector<double>& alphas) {
  std::vector<Point> rows;
  switch (m) {
    case Method::kNumerical: {
      rows.resize(alphas.size());
      Point end;
      rows.resize(lunar::descent::numerical(p, alphas, rows, &end));
      end.alpha_rad = 0.0;
      rows.push_back(end);
      break;
    }
    case Method::kLambert: {
      const lunar::descent::LambertSolution s(p);
      std::vector<double> all = alphas;
      all.push_back(0.0);
      rows.resize(all.size());
      s.trajectory(all, rows);
      break;
    }
    case Method::kConventional:
    case Method::kAdvanced: {
      const lunar::descent::TauSolution s(p, m == Method::kConventional ? 1.0 : o.tau);
      for (double a : alphas) rows.push_back(s.at(a));
      rows.push_back(s.at(0.0));
      break;
    }
  }
  return rows;
}

void print_rows(const std::vector<Point>& rows, const std::string& format) {
  if (format == "json") {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : rows) {
      j.push_back({{"alpha_deg", r.alpha_rad / kDeg},
                   {"t_s", r.t_s},
                   {"u_mps", r.u_mps},
                   {"y_m", r.y_m},
                   {"x_m", r.x_m},
                   {"c_m", r.c_m}});
    }
    std::cout << j.dump(1) << "\n";
    return;
  }
  std::printf("alpha_deg,t_s,u_mps,y_m,x_m,c_m\n");
  for (const auto& r : rows) {
    std::printf("%.10g,%.12g,%.12g,%.12g,%.12g,%.12g\n", r.alpha_rad / kDeg, r.t_s, r.u_mps, r.y_m, r.x_m, r.c_m);
  }
}

void compare(const Params& p, const Options& o) {
  const auto alphas = row_alphas(o);
  const Method methods[] = {Method::kNumerical, Method::kLambert, Method::kConventional, Method::kAdvanced};
  std::vector<std::vector<Point>> all;
  for (Method m : methods) all.push_back(solve(m, p, o, alphas));
  std::printf("alpha_deg");
  for (Method m : methods) {
    const char* n = lunar::descent::method_name(m);
    std::printf(",%s_t_s,%s_u_mps,%s_y_m,%s_x_m,%s_c_m", n, n, n, n, n);
  }
  std::printf("\n");
  const std::size_t n = all[0].size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i + 1 == n ? all[1].size() - 1 : i;  // the last numerical row is the limit row
    std::printf("%.10g", i + 1 == n ? 0.0 : alphas[i] / kDeg);
    for (const auto& rows : all) {
      const Point& r = rows[std::min(k, rows.size() - 1)];
      std::printf(",%.10g,%.10g,%.10g,%.10g,%.10g", r.t_s, r.u_mps, r.y_m, r.x_m, r.c_m);
    }
    std::printf("\n");
  }
  const Point& ref = all[0].back();
  std::printf("\n# end state (alpha -> 0) and difference to numerical (tau = %g for advanced)\n", o.tau);
  std::printf(
      "method,final_time_s,final_speed_mps,altitude_loss_m,downrange_m,crossrange_m,d_time_s,d_altitude_loss_m,d_"
      "downrange_m,d_crossrange_m\n");
  for (std::size_t m = 0; m < all.size(); ++m) {
    const Point& e = all[m].back();
    std::printf("%s,%.6f,%.6f,%.3f,%.3f,%.3f,%.6f,%.3f,%.3f,%.3f\n", lunar::descent::method_name(methods[m]), e.t_s,
                e.u_mps, p.y0_m - e.y_m, e.x_m, e.c_m, e.t_s - ref.t_s, (p.y0_m - e.y_m) - (p.y0_m - ref.y_m),
                e.x_m - ref.x_m, e.c_m - ref.c_m);
  }
}

struct TargetOptions {
  double altitude_m = 0.0;
  double speed_mps = 0.0;
  double alpha_deg = 0.0;
  double range_m = 0.0;
  double crossrange_m = 0.0;
  double n_min = 0.5;
  double n_max = 4.0;
  double gate_altitude_m = 2000.0;
  double gate_speed_mps = 50.0;
  std::string format = "text";
};

int run_target(const TargetOptions& t) {
  if (!(t.altitude_m > 0.0) || !std::isfinite(t.altitude_m)) bad("--altitude-m", num(t.altitude_m), "must be > 0");
  if (!(t.speed_mps > 0.0) || !std::isfinite(t.speed_mps)) bad("--speed-mps", num(t.speed_mps), "must be > 0");
  if (!(t.alpha_deg > 0.0 && t.alpha_deg < 180.0)) bad("--alpha-deg", num(t.alpha_deg), "must be in (0, 180)");
  if (!(t.range_m > 0.0) || !std::isfinite(t.range_m)) bad("--range-m", num(t.range_m), "must be > 0");
  if (!std::isfinite(t.crossrange_m) || std::fabs(t.crossrange_m) >= t.range_m) {
    bad("--crossrange-m", num(t.crossrange_m), "must be finite and smaller than --range-m in magnitude");
  }
  if (!(t.n_min > 0.0)) bad("--N-min", num(t.n_min), "must be > 0");
  if (!(t.n_max > t.n_min)) bad("--N-max", num(t.n_max), "must be > --N-min (" + num(t.n_min) + ")");
  if (!(t.gate_altitude_m > 0.0 && t.gate_altitude_m < t.altitude_m)) {
    bad("--gate-altitude-m", num(t.gate_altitude_m), "must be in (0, --altitude-m)");
  }
  if (!(t.gate_speed_mps > 0.0 && t.gate_speed_mps < t.speed_mps)) {
    bad("--gate-speed-mps", num(t.gate_speed_mps), "must be in (0, --speed-mps)");
  }
  if (t.format != "text" && t.format != "json") bad("--format", t.format, "must be text or json");
  lunar::descent::TargetingInput in;
  in.altitude_m = t.altitude_m;
  in.speed_mps = t.speed_mps;
  in.alpha_rad = t.alpha_deg * kDeg;
  in.range_m = t.range_m;
  in.crossrange_m = t.crossrange_m;
  in.N_min_mps2 = t.n_min;
  in.N_max_mps2 = t.n_max;
  lunar::descent::TargetingConfig cfg;
  cfg.gate_altitude_m = t.gate_altitude_m;
  cfg.gate_speed_mps = t.gate_speed_mps;
  const auto r = lunar::descent::target(in, cfg);
  if (t.format == "json") {
    std::cout << nlohmann::json{{"verdict", lunar::descent::verdict_name(r.verdict)},
                                {"reason", r.reason},
                                {"N_mps2", r.N_mps2},
                                {"psi_deg", r.psi_rad / kDeg},
                                {"burn_range_m", r.burn_range_m},
                                {"wait_range_m", r.wait_range_m},
                                {"gate_altitude_m", r.gate_altitude_m},
                                {"gate_alpha_deg", r.gate_alpha_rad / kDeg},
                                {"time_to_gate_s", r.time_to_gate_s},
                                {"tau_effective", r.tau_effective},
                                {"numerical_evaluations", r.numerical_evaluations}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("verdict: %s (%s)\n", lunar::descent::verdict_name(r.verdict), r.reason);
    if (r.verdict != lunar::descent::TargetingVerdict::kUnreachable) {
      std::printf(
          "N = %.6f m/s^2, psi = %.4f deg, burn downrange %.1f m in %.1f s, gate altitude %.1f m at alpha %.2f deg\n",
          r.N_mps2, r.psi_rad / kDeg, r.burn_range_m, r.time_to_gate_s, r.gate_altitude_m, r.gate_alpha_rad / kDeg);
      if (r.verdict == lunar::descent::TargetingVerdict::kWait) {
        std::printf("coast %.1f m before ignition\n", r.wait_range_m);
      }
      std::printf("effective tau of the trajectory space: %.3f; %d numerical predictions\n", r.tau_effective,
                  r.numerical_evaluations);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("lunar-traj: the seed paper's gravity-turn descent solutions");
  app.require_subcommand(1);
  Options o;
  auto* solve_cmd = app.add_subcommand("solve", "one solution, one row per alpha");
  add_common(solve_cmd, o, true);
  auto* compare_cmd =
      app.add_subcommand("compare", "the four solutions side by side, and their differences to numerical");
  add_common(compare_cmd, o, false);
  std::string fig_dir;
  auto* figures_cmd = app.add_subcommand("figures", "the paper's Figs. 4-10 as PNG and SVG (gnuplot)");
  figures_cmd->add_option("--out", fig_dir, "output directory")->required();
  figures_cmd->add_option("--N", o.N, "thrust/mass [m/s^2]");
  figures_cmd->add_option("--tau", o.tau, "advanced solution's tau");
  TargetOptions t;
  auto* target_cmd = app.add_subcommand("target", "choose N and the ignition point to reach the gate over the site");
  target_cmd->add_option("--altitude-m", t.altitude_m, "current altitude [m]")->required();
  target_cmd->add_option("--speed-mps", t.speed_mps, "current speed [m/s]")->required();
  target_cmd->add_option("--alpha-deg", t.alpha_deg, "current velocity pitch angle [deg]")->required();
  target_cmd->add_option("--range-m", t.range_m, "downrange to the site [m]")->required();
  target_cmd->add_option("--crossrange-m", t.crossrange_m, "cross range to the site [m]");
  target_cmd->add_option("--N-min", t.n_min, "lowest thrust/mass of the engine now [m/s^2]");
  target_cmd->add_option("--N-max", t.n_max, "highest thrust/mass of the engine now [m/s^2]");
  target_cmd->add_option("--gate-altitude-m", t.gate_altitude_m, "terminal gate altitude [m]");
  target_cmd->add_option("--gate-speed-mps", t.gate_speed_mps, "terminal gate speed [m/s]");
  target_cmd->add_option("--format", t.format, "text | json");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "lunar-traj: " << e.what() << "\n";
    return lunar::kExitBadInput;
  }
  if (target_cmd->parsed()) {
    return run_target(t);
  }
  const Params p = to_params(o);
  if (figures_cmd->parsed()) {
    return lunar::traj::write_figures(fig_dir, p, o.tau);
  }
  if (solve_cmd->parsed()) {
    const Method m = to_method(o.method);
    print_rows(solve(m, p, o, row_alphas(o)), o.format);
  } else {
    compare(p, o);
  }
  return 0;
}
