#pragma once
/// Overlapping Allan deviation of a rate signal sampled at a fixed interval, from its integral
/// (angle or velocity increments), as IEEE Std 952 describes it.

#include <cmath>
#include <cstddef>
#include <vector>

namespace lunar {

/// Allan deviation at cluster length m samples (tau = m * dt_s) of increments[i] (the integral of
/// the rate over sample i). Overlapping estimator; returns NaN when there are fewer than 2m+1
/// samples.
inline double allan_deviation(const std::vector<double>& cumulative, std::size_t m, double dt_s) {
  // cumulative[k] = sum of the first k increments (cumulative[0] = 0).
  const std::size_t n = cumulative.size() - 1;
  if (m == 0 || n < 2 * m + 1) {
    return std::nan("");
  }
  const double tau = static_cast<double>(m) * dt_s;
  long double sum = 0.0L;
  const std::size_t count = n - 2 * m + 1;
  for (std::size_t k = 0; k < count; ++k) {
    const double d = cumulative[k + 2 * m] - 2.0 * cumulative[k + m] + cumulative[k];
    sum += static_cast<long double>(d) * d;
  }
  return std::sqrt(static_cast<double>(sum / (2.0L * count))) / tau;
}

/// Running sum of increments with a leading zero, the input of allan_deviation().
inline std::vector<double> cumulative_sum(const std::vector<double>& increments) {
  std::vector<double> c(increments.size() + 1, 0.0);
  long double s = 0.0L;
  for (std::size_t i = 0; i < increments.size(); ++i) {
    s += increments[i];
    c[i + 1] = static_cast<double>(s);
  }
  return c;
}

}  // namespace lunar
