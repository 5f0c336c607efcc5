#pragma once
/// IMU error model: per axis, turn-on bias, Gauss-Markov bias instability, white noise (angle /
/// velocity random walk), scale factor, misalignment, saturation and quantisation (with the
/// remainder carried, as real IMUs do). Seeded; allocation-free after construction.
///
/// Bias instability B is the datasheet's Allan-deviation floor: the Gauss-Markov process
/// (correlation time bias_time_constant_s) is sized at construction so that the minimum of the
/// model's analytic Allan deviation (white noise + Gauss-Markov) equals B.

#include <cstdint>
#include <random>
#include <string>

#include "lunar/common/geometry.hpp"

namespace lunar::imu {

/// One sensor triad (gyros or accelerometers), SI units.
struct TriadSpec {
  double random_walk = 0.0;       ///< ARW [rad/sqrt(s)] or VRW [m/s/sqrt(s)]
  double bias_instability = 0.0;  ///< Allan floor [rad/s] or [m/s^2]
  /// Gauss-Markov correlation time; 0 = automatic, 4 (N/B)^2: white noise N/sqrt(tau) meets the
  /// floor B at (N/B)^2, and with T four times that, white noise plus Gauss-Markov has a local
  /// minimum (the floor) near T/2, inside the region before the Markov hump.
  double bias_time_constant_s = 0.0;
  double turn_on_bias = 0.0;      ///< 1-sigma run-to-run bias [rad/s] or [m/s^2]
  double scale_factor_ppm = 0.0;  ///< 1-sigma scale-factor error
  double misalignment_rad = 0.0;  ///< 1-sigma axis misalignment
  double range = 0.0;             ///< saturation [rad/s] or [m/s^2]; 0 = none
  double lsb = 0.0;               ///< quantum of an increment [rad] or [m/s]; 0 = none
};

struct ImuSpec {
  std::string name = "ideal";
  TriadSpec gyro;
  TriadSpec accel;
  bool ideal() const { return name == "ideal"; }
};

/// The parameter sets shipped with the bench: "ideal", "stim300", "ln200s". Throws
/// lunar::ConfigError for an unknown name.
ImuSpec imu_spec(const std::string& name);

/// Checks every field (>= 0, finite, time constant > 0); throws ConfigError naming the field.
void validate(const ImuSpec& s, const std::string& where);

/// The bias-instability floor is sought from 0.1 s up to kFloorSearchEnd * T (before the
/// Gauss-Markov Allan-deviation hump at 1.89 T, past which a Markov process decays like white
/// noise, which a flicker floor does not).
inline constexpr double kFloorSearchEnd = 1.0;

/// The correlation time used for s (its own, or the automatic 4 (N/B)^2).
double bias_time_constant(const TriadSpec& s);

/// Gauss-Markov 1-sigma that makes the Allan-deviation floor of white noise N plus a Gauss-Markov
/// process of correlation time T equal B (0 when N alone is already above B everywhere is
/// impossible: N/sqrt(tau) falls forever, so a solution always exists for B > 0).
double gauss_markov_sigma_for_floor(double N, double B, double T);

/// Analytic Allan deviation of white noise N plus Gauss-Markov (sigma, T) at tau.
double model_allan_deviation(double N, double sigma, double T, double tau);

/// Output status bits (the values of lunar::msg::SensorStatus).
inline constexpr std::uint32_t kImuSaturated = 2;

class ImuErrorModel {
 public:
  ImuErrorModel(const ImuSpec& spec, std::uint64_t seed);

  /// Measured increments over dt_s from the true ones; status gets kImuSaturated when an axis
  /// hit its range. Never allocates.
  void apply(double dt_s, const Vec3& dv_true, const Vec3& dtheta_true, Vec3& dv_out, Vec3& dtheta_out,
             std::uint32_t& status) noexcept;

  /// Adds a bias step (fault injection) [rad/s], [m/s^2].
  void add_bias(const Vec3& gyro_radps, const Vec3& accel_mps2) noexcept;

  const Vec3& gyro_bias() const { return gyro_.bias_total; }
  const Vec3& accel_bias() const { return accel_.bias_total; }

 private:
  struct Triad {
    TriadSpec spec;
    double gm_sigma = 0.0;
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();  ///< (I + scale) * misalignment
    Vec3 turn_on = Vec3::Zero();
    Vec3 gm = Vec3::Zero();
    Vec3 step = Vec3::Zero();
    Vec3 bias_total = Vec3::Zero();
    Vec3 remainder = Vec3::Zero();
  };
  void init(Triad& t, const TriadSpec& s);
  Vec3 measure(Triad& t, double dt_s, const Vec3& truth, bool& saturated) noexcept;

  bool ideal_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Triad gyro_;
  Triad accel_;
};

}  // namespace lunar::imu
