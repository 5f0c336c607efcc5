#include <boost/math/quadrature/tanh_sinh.hpp>
#include <cmath>
#include <limits>

#include "lunar/common/errors.hpp"
#include "lunar/descent/descent.hpp"

namespace lunar::descent {
namespace {

double binom(int n, int k) {
  if (k < 0 || k > n) {
    return 0.0;
  }
  double c = 1.0;
  for (int i = 1; i <= k; ++i) {
    c = c * (n - k + i) / i;
  }
  return c;
}

/// (1 - r^e) / e from lr = log(r), accurate for r near 1; r = 0 (lr = -inf) gives 1/e.
double one_minus_pow_over(double lr, double e) noexcept {
  return -std::expm1(e * lr) / e;
}

// Errors come back as NaN, never as exceptions: at_by_quadrature() is noexcept.
using NoThrow =
    boost::math::policies::policy<boost::math::policies::evaluation_error<boost::math::policies::ignore_error>,
                                  boost::math::policies::domain_error<boost::math::policies::ignore_error>>;

boost::math::quadrature::tanh_sinh<double, NoThrow>& integrator() {
  static thread_local boost::math::quadrature::tanh_sinh<double, NoThrow> q;  // Boost 1.74: integrate() is not const
  return q;
}

}  // namespace

TauSolution::TauSolution(const Params& p, double tau)
    : p_(p), tau_(tau), closed_form_(false), w0_(std::tan(0.5 * p.alpha0_rad)), m_(tau * (p.rho() - 1.0)) {
#if defined(__cpp_exceptions)
  validate(p);
#else
  LUNAR_ASSERT(valid(p));  // board build: the flight code checks its parameters before
#endif
  const int n = static_cast<int>(std::lround(tau));
  closed_form_ = std::fabs(tau - n) < 1e-12 && n >= 1 && n <= kMaxClosedFormTau;
  const double q_tau = std::pow(1.0 + w0_ * w0_, -tau);  // (1 + w0^2)^-tau
  kt_ = tau * p.u0_mps / p.g_mps2 * q_tau;
  kx_ = 2.0 * tau * p.u0_mps * p.u0_mps * w0_ / p.g_mps2 * q_tau * q_tau;
  kl_ = tau * p.u0_mps * p.u0_mps / p.g_mps2 * q_tau * q_tau;
  if (closed_form_) {
    const double w2 = w0_ * w0_;
    double pw = 1.0;
    for (int j = 0; j <= n; ++j, pw *= w2) {
      ct_[j] = binom(n, j) * pw;
    }
    pw = 1.0;
    for (int j = 0; j <= 2 * n - 1; ++j, pw *= w2) {
      cx_[j] = binom(2 * n - 1, j) * pw;
    }
    pw = 1.0;
    for (int j = 0; j <= 2 * n; ++j, pw *= w2) {
      cl_[j] = (binom(2 * n - 1, j) - binom(2 * n - 1, j - 1)) * pw;  // (1 + w^2)^(2n-1) (1 - w^2)
    }
  }
}

Point TauSolution::at(double alpha) const noexcept {
  if (!closed_form_) {
    return at_by_quadrature(alpha);
  }
  const int n = static_cast<int>(std::lround(tau_));
  const double w = alpha > 0.0 ? std::tan(0.5 * alpha) : 0.0;
  const double r = w / w0_;
  const double lr = alpha > 0.0 ? std::log(r) : -std::numeric_limits<double>::infinity();
  Point pt;
  pt.alpha_rad = alpha;
  pt.u_mps = alpha > 0.0 ? p_.u0_mps * std::pow((1.0 + w * w) / (1.0 + w0_ * w0_), tau_) * std::exp(m_ * lr) : 0.0;
  double st = 0.0;
  for (int j = 0; j <= n; ++j) {
    st += ct_[j] * one_minus_pow_over(lr, m_ + 2.0 * j);
  }
  double sx = 0.0;
  for (int j = 0; j <= 2 * n - 1; ++j) {
    sx += cx_[j] * one_minus_pow_over(lr, 2.0 * m_ + 2.0 * j + 1.0);
  }
  double sl = 0.0;
  for (int j = 0; j <= 2 * n; ++j) {
    sl += cl_[j] * one_minus_pow_over(lr, 2.0 * m_ + 2.0 * j);
  }
  pt.t_s = kt_ * st;
  pt.x_m = kx_ * std::cos(p_.psi_rad) * sx;
  pt.c_m = kx_ * std::sin(p_.psi_rad) * sx;
  pt.y_m = p_.y0_m - kl_ * sl;
  return pt;
}

Point TauSolution::at_by_quadrature(double alpha) const noexcept {
  if (alpha >= p_.alpha0_rad) {
    return Point{alpha, 0.0, p_.u0_mps, p_.y0_m, 0.0, 0.0};
  }
  const double w = alpha > 0.0 ? std::tan(0.5 * alpha) : 0.0;
  const double r = w / w0_;
  const double w2 = w0_ * w0_;
  const double tau = tau_;
  const double m = m_;
  auto& q = integrator();
  const double tol = 1e-14;
  // Integrands in s = tan(a/2) / tan(a0/2), from r to 1 (see the closed form's derivation).
  // s = 0 is an integrable endpoint (the exponents m - 1, 2m, 2m - 1 exceed -1): never evaluated there.
  const double it = q.integrate(
      [&](double s) { return s > 0.0 ? std::pow(1.0 + w2 * s * s, tau) * std::pow(s, m - 1.0) : 0.0; }, r, 1.0, tol);
  const double ix = q.integrate(
      [&](double s) { return s > 0.0 ? std::pow(1.0 + w2 * s * s, 2.0 * tau - 1.0) * std::pow(s, 2.0 * m) : 0.0; }, r,
      1.0, tol);
  const double il = q.integrate(
      [&](double s) {
        return s > 0.0 ? std::pow(1.0 + w2 * s * s, 2.0 * tau - 1.0) * (1.0 - w2 * s * s) * std::pow(s, 2.0 * m - 1.0)
                       : 0.0;
      },
      r, 1.0, tol);
  Point pt;
  pt.alpha_rad = alpha;
  pt.u_mps = alpha > 0.0 ? p_.u0_mps * std::pow((1.0 + w * w) / (1.0 + w2), tau) * std::pow(r, m) : 0.0;
  pt.t_s = kt_ * it;
  pt.x_m = kx_ * std::cos(p_.psi_rad) * ix;
  pt.c_m = kx_ * std::sin(p_.psi_rad) * ix;
  pt.y_m = p_.y0_m - kl_ * il;
  return pt;
}

}  // namespace lunar::descent
