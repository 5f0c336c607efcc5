#include "lunar/guidance/config.hpp"

#include <string>

#include "lunar/common/errors.hpp"

// The flight configuration's own consistency checks: apart from the core (the bench's parsers and
// their fuzz target link this file alone).
namespace lunar::guidance {
namespace {

/// The minimum thrust/mass may exceed the planned terminal deceleration by this much [m/s^2]
/// (beyond it the terminal descent cannot be flown near touchdown).
constexpr double kMaxMinThrustExcess_mps2 = 10.0;

}  // namespace

const char* Config::check() const noexcept {
  if (rates.guidance_period_ns % rates.imu_period_ns != 0) {
    return "rates.guidance_hz: the period must be a multiple of the IMU period";
  }
  if (rates.altimeter_period_ns % rates.imu_period_ns != 0 || rates.velocimeter_period_ns % rates.imu_period_ns != 0) {
    return "rates: the altimeter and velocimeter periods must be multiples of the IMU period";
  }
  if (vehicle.throttle_min > vehicle.throttle_max) {
    return "vehicle.throttle_min: must be <= vehicle.throttle_max";
  }
  if (vehicle.max_thrust_N * vehicle.throttle_min / (vehicle.dry_mass_kg + vehicle.propellant_kg) >
      guidance.terminal_decel_mps2 + kMaxMinThrustExcess_mps2) {
    return "vehicle.throttle_min: the minimum thrust cannot be held near touchdown";
  }
  return nullptr;
}

#if defined(__cpp_exceptions)
void Config::validate(const char* file) const {
  if (const char* e = check()) {
    throw ConfigError(std::string(file) + ": " + e);
  }
}
#endif

}  // namespace lunar::guidance
