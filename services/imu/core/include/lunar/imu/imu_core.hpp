#pragma once
/// Sensor emulator: IMU delta-v / delta-angle from the plant's exact increments (through the
/// scenario's IMU error model), the altimeter's slant range and the Doppler velocimeter's
/// surface-relative velocity (with noise, bias and dropouts). Seeded by the scenario. Pure: no DDS.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/imu/error_model.hpp"

namespace lunar::imu {

struct Config {
  Scenario scenario;
  void validate() const;
};

/// What the IMU core reads from one TruthState.
struct TruthInput {
  std::int64_t t_ns = 0;
  std::int64_t interval_start_ns = 0;
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();
  Quat q_IB = Quat::Identity();
  Vec3 dv_B_mps = Vec3::Zero();
  Vec3 dtheta_B_rad = Vec3::Zero();
  bool contact = false;  ///< the plant's contact flag (touchdown probes)
};

struct ImuOutput {
  std::int64_t t_ns = 0;  ///< end of the interval
  std::int64_t interval_ns = 0;
  Vec3 dv_B_mps = Vec3::Zero();
  Vec3 dtheta_B_rad = Vec3::Zero();
  bool compensated = true;  ///< increments are exact integrals: coning/sculling included
  std::uint32_t status = 0;
};

struct AltimeterOutput {
  std::int64_t t_ns = 0;
  double range_m = 0.0;
  Vec3 beam_B = -Vec3::UnitX();
  bool valid = false;
  std::uint32_t status = 0;
  bool contact = false;  ///< touchdown probes closed
};

struct VelocimeterOutput {
  std::int64_t t_ns = 0;
  Vec3 v_rel_B_mps = Vec3::Zero();  ///< least-squares solution from the valid beams
  bool valid = false;               ///< at least three beams valid
  std::uint32_t status = 0;
  std::array<double, 4> beam_los_mps{};  ///< each beam's line-of-sight velocity
  std::uint32_t beam_valid_mask = 0;
};

struct Outputs {
  std::optional<ImuOutput> imu;
  std::optional<AltimeterOutput> altimeter;
  std::optional<VelocimeterOutput> velocimeter;
};

/// Status bits (same values as lunar::msg::SensorStatus).
inline constexpr std::uint32_t kStatusValid = 1;
inline constexpr std::uint32_t kStatusDropout = 4;
inline constexpr std::uint32_t kStatusStuck = 8;
inline constexpr std::uint32_t kStatusOutOfRange = 16;

class ImuCore {
 public:
  explicit ImuCore(const Config& cfg);
  void reset(std::int64_t t0_ns);

  /// Consumes the truth of one bus step (stamped t_ns) and returns the samples due at t_ns.
  /// A truth input with NaN/inf or out of sequence is rejected (counted, nothing emitted).
  Outputs step(std::int64_t t_ns, const TruthInput& truth);

  std::uint64_t rejected_inputs() const { return rejected_; }
  /// The configuration it was made with.
  const Config& config() const { return cfg_; }
  /// Its sensors' configuration by scenario path (OUT/applied/imu.json).
  std::map<std::string, double> applied_values() const;

 private:
  Config cfg_;
  MoonModel moon_;
  std::int64_t last_t_ns_ = 0;
  std::int64_t acc_start_ns_ = 0;
  Vec3 acc_dv_B_ = Vec3::Zero();   ///< accumulated, in the body frame at the IMU interval start
  Quat acc_q_ = Quat::Identity();  ///< attitude increment since the IMU interval start
  std::uint64_t rejected_ = 0;
  bool fault_active(const std::string& type, std::int64_t t_ns) const;
  VelocimeterOutput velocimeter(std::int64_t t_ns, const TruthInput& truth);
  std::array<Vec3, 4> beams_B_{};  ///< unit beam directions, body frame
  ImuErrorModel errors_;
  std::vector<bool> bias_jump_done_;
  ImuOutput last_imu_;
  std::mt19937_64 rng_;  ///< altimeter and velocimeter noise
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace lunar::imu
