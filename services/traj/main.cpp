// lunar-traj: offline reference trajectories of the seed paper (solve, compare).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "lunar/common/errors.hpp"
#include "lunar/descent/descent.hpp"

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
  if (!(o.N > o.g) || !std::isfinite(o.N)) bad("--N", num(o.N), "must be > --g (" + num(o.g) + "): otherwise the turn never ends");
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
      j.push_back({{"alpha_deg", r.alpha_rad / kDeg}, {"t_s", r.t_s}, {"u_mps", r.u_mps}, {"y_m", r.y_m}, {"x_m", r.x_m}, {"c_m", r.c_m}});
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
  std::printf("method,final_time_s,final_speed_mps,altitude_loss_m,downrange_m,crossrange_m,d_time_s,d_altitude_loss_m,d_downrange_m,d_crossrange_m\n");
  for (std::size_t m = 0; m < all.size(); ++m) {
    const Point& e = all[m].back();
    std::printf("%s,%.6f,%.6f,%.3f,%.3f,%.3f,%.6f,%.3f,%.3f,%.3f\n", lunar::descent::method_name(methods[m]), e.t_s, e.u_mps,
                p.y0_m - e.y_m, e.x_m, e.c_m, e.t_s - ref.t_s, (p.y0_m - e.y_m) - (p.y0_m - ref.y_m), e.x_m - ref.x_m,
                e.c_m - ref.c_m);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("lunar-traj: the seed paper's gravity-turn descent solutions");
  app.require_subcommand(1);
  Options o;
  auto* solve_cmd = app.add_subcommand("solve", "one solution, one row per alpha");
  add_common(solve_cmd, o, true);
  auto* compare_cmd = app.add_subcommand("compare", "the four solutions side by side, and their differences to numerical");
  add_common(compare_cmd, o, false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "lunar-traj: " << e.what() << "\n";
    return lunar::kExitBadInput;
  }
  const Params p = to_params(o);
  if (solve_cmd->parsed()) {
    const Method m = to_method(o.method);
    print_rows(solve(m, p, o, row_alphas(o)), o.format);
  } else {
    compare(p, o);
  }
  return 0;
}
