#include "lunar/imu/error_model.hpp"

#include <cmath>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"

namespace lunar::imu {
namespace {

constexpr double kDegPerHour = kDegToRad / 3600.0;  // [rad/s] per [deg/h]
constexpr double kPerSqrtHour = 1.0 / 60.0;         // [1/sqrt(s)] per [1/sqrt(h)]
constexpr double kMicroG = 9.80665e-6;              // [m/s^2]

}  // namespace

ImuSpec imu_spec(const std::string& name) {
  ImuSpec s;
  s.name = name;
  if (name == "ideal") {
    return s;
  }
  if (name == "stim300") {
    // Safran STIM300 (10 g accelerometers), public datasheet: gyro ARW 0.15 deg/sqrt(h), bias
    // instability 0.3 deg/h, range +-400 deg/s; accel VRW 0.06 m/s/sqrt(h), bias instability
    // 0.05 mg, range +-10 g. Run-to-run, scale-factor and misalignment figures are of the
    // datasheet's order (bias +-250 deg/h is the uncompensated spec; 10 deg/h after the
    // calibration a flight unit gets is used here).
    // Bias time constant 0: automatic (see TriadSpec::bias_time_constant_s).
    s.gyro = {
        0.15 * kDegToRad * kPerSqrtHour, 0.3 * kDegPerHour, 0.0, 10.0 * kDegPerHour, 500.0, 1e-3, 400.0 * kDegToRad,
        std::ldexp(1.0, -21) * kDegToRad};
    s.accel = {0.06 * kPerSqrtHour, 50.0 * kMicroG,      0.0, 2000.0 * kMicroG, 500.0, 1e-3,
               10.0 * 9.80665,      std::ldexp(1.0, -22)};
    return s;
  }
  if (name == "ln200s") {
    // Northrop Grumman LN-200S, public datasheet: gyro ARW 0.07 deg/sqrt(h), bias 1 deg/h
    // (repeatability), range +-1000 deg/s; accel VRW 50 ug/sqrt(Hz), bias 300 ug, range +-40 g.
    // The in-run bias instability (Allan floor) is taken as 0.1 deg/h and 50 ug.
    s.gyro = {0.07 * kDegToRad * kPerSqrtHour,
              0.1 * kDegPerHour,
              0.0,
              1.0 * kDegPerHour,
              100.0,
              0.1e-3,
              1000.0 * kDegToRad,
              std::ldexp(1.0, -19)};
    s.accel = {50.0 * kMicroG, 50.0 * kMicroG,      0.0, 300.0 * kMicroG, 300.0, 0.1e-3,
               40.0 * 9.80665, std::ldexp(1.0, -14)};
    return s;
  }
  throw ConfigError("imu = " + name + ": must be one of ideal, stim300, ln200s");
}

void validate(const ImuSpec& s, const std::string& where) {
  const auto check = [&](const char* triad, const TriadSpec& t) {
    const auto bad = [&](const char* field, double v, const char* bound) {
      throw ConfigError(where + "." + triad + "." + field + " = " + std::to_string(v) + ": " + bound);
    };
    const auto nonneg = [&](const char* f, double v) {
      if (!(v >= 0.0) || !std::isfinite(v)) bad(f, v, "must be a finite number >= 0");
    };
    nonneg("random_walk", t.random_walk);
    nonneg("bias_instability", t.bias_instability);
    nonneg("turn_on_bias", t.turn_on_bias);
    nonneg("scale_factor_ppm", t.scale_factor_ppm);
    nonneg("misalignment_rad", t.misalignment_rad);
    nonneg("range", t.range);
    nonneg("lsb", t.lsb);
    nonneg("bias_time_constant_s", t.bias_time_constant_s);
  };
  check("gyro", s.gyro);
  check("accel", s.accel);
}

double model_allan_deviation(double N, double sigma, double T, double tau) {
  const double x = tau / T;
  // Gauss-Markov: sigma^2 T / tau [2 - (T / tau)(3 - 4 e^-x + e^-2x)]
  const double gm = sigma * sigma * (T / tau) * (2.0 - (3.0 - 4.0 * std::exp(-x) + std::exp(-2.0 * x)) / x);
  return std::sqrt(N * N / tau + std::max(gm, 0.0));
}

namespace {
/// The floor: the minimum of the Allan deviation from 0.1 s up to kFloorSearchEnd * T.
double floor_of(double N, double sigma, double T) {
  double best = 1e300;
  for (double lt = -1.0; lt <= std::log10(kFloorSearchEnd * T); lt += 0.01) {
    best = std::min(best, model_allan_deviation(N, sigma, T, std::pow(10.0, lt)));
  }
  return best;
}
}  // namespace

double gauss_markov_sigma_for_floor(double N, double B, double T) {
  if (B <= 0.0) {
    return 0.0;
  }
  double lo = 0.0;
  double hi = 10.0 * B;
  while (floor_of(N, hi, T) < B) {
    hi *= 2.0;
  }
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (floor_of(N, mid, T) < B ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ImuErrorModel::ImuErrorModel(const ImuSpec& spec, std::uint64_t seed) : ideal_(spec.ideal()), rng_(seed) {
  validate(spec, "sensors.imu");
  init(gyro_, spec.gyro);
  init(accel_, spec.accel);
}

double bias_time_constant(const TriadSpec& s) {
  if (s.bias_time_constant_s > 0.0) {
    return s.bias_time_constant_s;
  }
  if (s.random_walk > 0.0 && s.bias_instability > 0.0) {
    const double r = s.random_walk / s.bias_instability;
    return 4.0 * r * r;  // 4 (N/B)^2: the floor is a local minimum near T/2 (see the header)
  }
  return 300.0;
}

void ImuErrorModel::init(Triad& t, const TriadSpec& s) {
  t.spec = s;
  t.spec.bias_time_constant_s = bias_time_constant(s);
  t.gm_sigma = gauss_markov_sigma_for_floor(s.random_walk, s.bias_instability, t.spec.bias_time_constant_s);
  Eigen::Matrix3d mis = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        mis(i, j) = s.misalignment_rad * normal_(rng_);
      }
    }
  }
  Eigen::Matrix3d scale = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    scale(i, i) += s.scale_factor_ppm * 1e-6 * normal_(rng_);
  }
  t.M = scale * mis;
  for (int i = 0; i < 3; ++i) {
    t.turn_on[i] = s.turn_on_bias * normal_(rng_);
    t.gm[i] = t.gm_sigma * normal_(rng_);  // stationary start
  }
  t.bias_total = t.turn_on + t.gm;
}

Vec3 ImuErrorModel::measure(Triad& t, double dt_s, const Vec3& truth, bool& saturated) noexcept {
  const TriadSpec& s = t.spec;
  // Bias: constant turn-on part + first-order Gauss-Markov + injected steps; averaged over dt.
  const double phi = std::exp(-dt_s / s.bias_time_constant_s);
  const double q = t.gm_sigma * std::sqrt(std::max(0.0, 1.0 - phi * phi));
  Vec3 gm_mid;
  for (int i = 0; i < 3; ++i) {
    const double next = phi * t.gm[i] + q * normal_(rng_);
    gm_mid[i] = 0.5 * (t.gm[i] + next);
    t.gm[i] = next;
  }
  t.bias_total = t.turn_on + t.gm + t.step;
  Vec3 out = t.M * truth + (t.turn_on + gm_mid + t.step) * dt_s;
  const double sd = s.random_walk * std::sqrt(dt_s);
  for (int i = 0; i < 3; ++i) {
    out[i] += sd * normal_(rng_);
    if (s.range > 0.0 && std::fabs(out[i]) > s.range * dt_s) {
      out[i] = std::copysign(s.range * dt_s, out[i]);
      saturated = true;
    }
    if (s.lsb > 0.0) {  // quantise, carrying the remainder into the next sample
      const double v = out[i] + t.remainder[i];
      const double qv = s.lsb * std::round(v / s.lsb);
      t.remainder[i] = v - qv;
      out[i] = qv;
    }
  }
  return out;
}

void ImuErrorModel::apply(double dt_s, const Vec3& dv_true, const Vec3& dtheta_true, Vec3& dv_out, Vec3& dtheta_out,
                          std::uint32_t& status) noexcept {
  if (ideal_) {  // error-free, but an injected bias step still shows
    dv_out = dv_true + accel_.step * dt_s;
    dtheta_out = dtheta_true + gyro_.step * dt_s;
    return;
  }
  bool saturated = false;
  dtheta_out = measure(gyro_, dt_s, dtheta_true, saturated);
  dv_out = measure(accel_, dt_s, dv_true, saturated);
  if (saturated) {
    status |= kImuSaturated;
  }
}

void ImuErrorModel::add_bias(const Vec3& gyro_radps, const Vec3& accel_mps2) noexcept {
  gyro_.step += gyro_radps;
  accel_.step += accel_mps2;
}

}  // namespace lunar::imu
