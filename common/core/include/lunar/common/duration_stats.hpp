#pragma once
/// Wall-clock durations (latencies, step jitter) in nanoseconds, kept to compute percentiles
/// at the end: the bridge's and the board's latencies, the plant's real-time step timing.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lunar {

class DurationStats {
 public:
  /// Keeps at most `capacity` samples (later ones are counted in size() but not kept): bounded
  /// memory over any run (2 million: an hour of 1 kHz steps and more).
  explicit DurationStats(std::size_t capacity = 2'000'000) : capacity_(capacity) {}

  void add(std::int64_t ns) {
    ++count_;
    max_ = count_ == 1 ? ns : std::max(max_, ns);
    if (v_.size() < capacity_) {
      v_.push_back(ns);
    }
  }
  /// Percentile p (0..100) of the kept samples [us]; 0 when empty (nearest rank).
  double percentile_us(double p) const {
    if (v_.empty()) {
      return 0.0;
    }
    std::vector<std::int64_t> s = v_;
    const auto k = static_cast<std::size_t>(p / 100.0 * static_cast<double>(s.size() - 1) + 0.5);
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    return static_cast<double>(s[k]) / 1000.0;
  }
  /// Largest sample of all added [us]; 0 when empty.
  double max_us() const { return count_ == 0 ? 0.0 : static_cast<double>(max_) / 1000.0; }
  /// Samples added (kept or not).
  std::uint64_t size() const { return count_; }
  void clear() {
    v_.clear();
    count_ = 0;
    max_ = 0;
  }

 private:
  std::size_t capacity_;
  std::vector<std::int64_t> v_;
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace lunar
