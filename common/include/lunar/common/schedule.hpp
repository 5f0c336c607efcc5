#pragma once
/// The lockstep schedule every process derives from the same scenario: which samples are due at
/// bus step time t_ns. Sensors produce from the first step on (t > 0: an increment needs an
/// interval); guidance answers at t = 0 too (its first command comes from the handover state).

#include <cstdint>

#include "lunar/common/scenario.hpp"
#include "lunar/common/time.hpp"

namespace lunar {

class Schedule {
 public:
  explicit Schedule(const RatesConfig& r) : r_(r) {}
  bool imu_due(std::int64_t t_ns) const { return t_ns > 0 && is_due(t_ns, r_.imu_period_ns); }
  bool altimeter_due(std::int64_t t_ns) const { return t_ns > 0 && is_due(t_ns, r_.altimeter_period_ns); }
  bool velocimeter_due(std::int64_t t_ns) const { return t_ns > 0 && is_due(t_ns, r_.velocimeter_period_ns); }
  bool guidance_due(std::int64_t t_ns) const { return is_due(t_ns, r_.guidance_period_ns); }
  std::int64_t bus_step_ns() const { return r_.bus_step_ns; }
  std::int64_t guidance_period_ns() const { return r_.guidance_period_ns; }
  /// Time of bus step k.
  std::int64_t step_time(std::uint64_t k) const { return static_cast<std::int64_t>(k) * r_.bus_step_ns; }

 private:
  RatesConfig r_;
};

}  // namespace lunar
