#pragma once
/// Simulation time: int64 nanoseconds from scenario start, passed as an argument, never read.

#include <cmath>
#include <cstdint>

namespace lunar {

inline constexpr std::int64_t kNsPerS = 1'000'000'000;
inline constexpr std::int64_t kNsPerMs = 1'000'000;

/// Seconds from nanoseconds.
constexpr double ns_to_s(std::int64_t t_ns) {
  return static_cast<double>(t_ns) * 1e-9;
}

/// Nanoseconds from seconds, rounded to the nearest nanosecond.
inline std::int64_t s_to_ns(double t_s) {
  return std::llround(t_s * 1e9);
}

/// True when a periodic activity with period period_ns is due at t_ns (t_ns a multiple of it).
constexpr bool is_due(std::int64_t t_ns, std::int64_t period_ns) {
  return period_ns > 0 && t_ns % period_ns == 0;
}

}  // namespace lunar
