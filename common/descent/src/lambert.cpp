#include <boost/math/policies/policy.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/math/special_functions/lambert_w.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>

#include "lunar/common/errors.hpp"
#include "lunar/descent/descent.hpp"

namespace lunar::descent {
namespace {

// Errors are returned, never thrown: the guidance loop calls this.
using NoThrow =
    boost::math::policies::policy<boost::math::policies::domain_error<boost::math::policies::ignore_error>,
                                  boost::math::policies::overflow_error<boost::math::policies::ignore_error>,
                                  boost::math::policies::evaluation_error<boost::math::policies::ignore_error>>;

boost::math::quadrature::tanh_sinh<double, NoThrow>& integrator() {
  static thread_local boost::math::quadrature::tanh_sinh<double, NoThrow> q;  // Boost 1.74: integrate() is not const
  return q;
}

}  // namespace

LambertSolution::LambertSolution(const Params& p) : p_(p), v0_(p.u0_mps * p.u0_mps / (p.g_mps2 * p.radius_m)) {
#if defined(__cpp_exceptions)
  validate(p);
#else
  LUNAR_ASSERT(valid(p));  // board build: the flight code checks its parameters before
#endif
  alpha_max_ = p.alpha0_rad;
  if (v0_ > 1.0) {
    // The start lies on W-1: alpha rises until v = 1 (z = -1/e), where log(-z) = -1.
    auto f = [&](double a) { return log_minus_z(a) + 1.0; };
    boost::math::tools::eps_tolerance<double> tol(52);
    std::uintmax_t iters = 200;
    const double hi = std::numbers::pi - 1e-9;
    if (f(hi) > 0.0) {
      const auto r = boost::math::tools::toms748_solve(f, p.alpha0_rad, hi, tol, iters, NoThrow());
      alpha_max_ = 0.5 * (r.first + r.second);
    }
  }
}

double LambertSolution::log_minus_z(double a) const noexcept {
  // z = -v0 e^-v0 (sin a0 / sin a)^2 (tan(a/2) / tan(a0/2))^(2 rho)  (ERRATA: corrected Eq. (14))
  return std::log(v0_) - v0_ + 2.0 * std::log(std::sin(p_.alpha0_rad) / std::sin(a)) +
         2.0 * p_.rho() * std::log(std::tan(0.5 * a) / std::tan(0.5 * p_.alpha0_rad));
}

double LambertSolution::v_of(double a, bool lower_branch) const noexcept {
  const double lz = log_minus_z(a);
  if (lz >= -1.0) {
    return 1.0;  // at (or numerically past) the turning point
  }
  const double z = -std::exp(lz);
  return lower_branch ? -boost::math::lambert_wm1(z, NoThrow()) : -boost::math::lambert_w0(z, NoThrow());
}

double LambertSolution::speed(double a) const noexcept {
  if (a <= 0.0) {
    return 0.0;
  }
  return std::sqrt(p_.g_mps2 * p_.radius_m * v_of(a, false));
}

LambertSolution::Integrals LambertSolution::segment(double lo, double hi, bool lower_branch) const noexcept {
  Integrals r;
  if (hi <= lo) {
    return r;
  }
  const double g = p_.g_mps2;
  const double R = p_.radius_m;
  // |dt/dalpha| = u / (g |v - 1| sin a); singular (integrably) at the turning point and at 0.
  const auto dt = [&](double a) {
    if (a <= 0.0) {
      return 0.0;
    }
    const double v = v_of(a, lower_branch);
    const double d = std::fabs(v - 1.0);
    return d > 0.0 ? std::sqrt(g * R * v) / (g * d * std::sin(a)) : 0.0;
  };
  const auto ft = [&](double a) { return dt(a); };
  const auto fl = [&](double a) {
    return a > 0.0 ? std::sqrt(g * R * v_of(a, lower_branch)) * std::cos(a) * dt(a) : 0.0;
  };
  const auto fs = [&](double a) {
    return a > 0.0 ? std::sqrt(g * R * v_of(a, lower_branch)) * std::sin(a) * dt(a) : 0.0;
  };
  const bool singular_end = lo <= 0.0 || hi >= alpha_max_ * (1.0 - 1e-12) || lower_branch;
  if (singular_end) {
    auto& q = integrator();
    r.t = q.integrate(ft, lo, hi, 1e-12);
    r.loss = q.integrate(fl, lo, hi, 1e-12);
    r.s = q.integrate(fs, lo, hi, 1e-12);
  } else {
    using GK = boost::math::quadrature::gauss_kronrod<double, 21, NoThrow>;
    r.t = GK::integrate(ft, lo, hi, 10, 1e-12);
    r.loss = GK::integrate(fl, lo, hi, 10, 1e-12);
    r.s = GK::integrate(fs, lo, hi, 10, 1e-12);
  }
  return r;
}

Point LambertSolution::make_point(double alpha, const Integrals& acc) const noexcept {
  Point pt;
  pt.alpha_rad = alpha;
  pt.t_s = acc.t;
  pt.u_mps = speed(alpha);
  pt.y_m = p_.y0_m - acc.loss;
  pt.x_m = acc.s * std::cos(p_.psi_rad);
  pt.c_m = acc.s * std::sin(p_.psi_rad);
  return pt;
}

Point LambertSolution::at(double alpha) const noexcept {
  if (alpha >= p_.alpha0_rad) {
    return Point{alpha, 0.0, p_.u0_mps, p_.y0_m, 0.0, 0.0};  // the start (on W-1 when v0 > 1)
  }
  Integrals acc = v0_ > 1.0 ? segment(p_.alpha0_rad, alpha_max_, true) : Integrals{};  // rising on W-1
  const Integrals down = segment(std::max(alpha, 0.0), alpha_max_, false);             // descending on W0
  acc.t += down.t;
  acc.loss += down.loss;
  acc.s += down.s;
  return make_point(alpha, acc);
}

void LambertSolution::trajectory(std::span<const double> alphas, std::span<Point> out) const noexcept {
  // Cumulative: each sample adds the segment from the previous one (alphas descending).
  Integrals acc = v0_ > 1.0 ? segment(p_.alpha0_rad, alpha_max_, true) : Integrals{};
  double prev = alpha_max_;
  const std::size_t n = std::min(alphas.size(), out.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double a = std::max(alphas[i], 0.0);
    if (a >= p_.alpha0_rad && (v0_ <= 1.0 || i == 0)) {
      out[i] = Point{a, 0.0, p_.u0_mps, p_.y0_m, 0.0, 0.0};
      if (v0_ <= 1.0) {
        prev = p_.alpha0_rad;
      }
      continue;
    }
    const Integrals d = segment(a, prev, false);
    acc.t += d.t;
    acc.loss += d.loss;
    acc.s += d.s;
    prev = a;
    out[i] = make_point(a, acc);
  }
}

}  // namespace lunar::descent
