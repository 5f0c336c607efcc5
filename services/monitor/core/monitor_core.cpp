#include "lunar/monitor/monitor_core.hpp"

#include <stdexcept>
#include <utility>

namespace lunar::monitor {

void StreamTracker::add(const std::string& topic, const std::string& source, std::uint32_t seq,
                        std::int64_t sim_time_ns, const std::uint8_t* bytes, std::size_t size, bool finite) {
  StreamStats& s = streams_[topic + "/" + source];
  if (!finite) {
    ++s.non_finite;
  }
  bool newest = true;
  if (s.samples > 0) {
    if (seq <= s.last_seq) {
      ++s.out_of_order;  // a repeat or a late one: last_seq stays the highest seen
      newest = false;
    } else if (seq > s.last_seq + 1) {
      s.gaps += seq - s.last_seq - 1;
    }
  } else {
    s.first_seq = seq;
    if (seq > 1 && joined_mid_run_) {
      s.before_first = seq - 1;  // sent before this recorder existed
    } else if (seq > 1) {
      s.gaps += seq - 1;  // the first samples of this writer never arrived
    }
  }
  ++s.samples;
  if (newest) {
    s.last_seq = seq;
    s.last_sim_time_ns = sim_time_ns;
  }
  s.digest.add(bytes, size);
}

std::uint64_t StreamTracker::total_before_first() const {
  std::uint64_t n = 0;
  for (const auto& [k, s] : streams_) {
    n += s.before_first;
  }
  return n;
}

std::uint64_t StreamTracker::total_non_finite() const {
  std::uint64_t n = 0;
  for (const auto& [k, s] : streams_) {
    n += s.non_finite;
  }
  return n;
}

NonFiniteCheck::NonFiniteCheck(omgidl::Schema schema, std::string type_name)
    : schema_(std::move(schema)), type_name_(std::move(type_name)) {
  std::string error;
  if (!schema_.columns(type_name_, columns_, &error) || !schema_.floating_columns(type_name_, floating_, &error)) {
    throw std::invalid_argument("NonFiniteCheck: " + error);
  }
}

NonFiniteCheck::Result NonFiniteCheck::check(std::span<const std::uint8_t> cdr, std::string* what) {
  std::string error;
  if (!schema_.decode(type_name_, cdr, values_, &error)) {
    if (what != nullptr) {
      *what = error;
    }
    return Result::kUndecodable;
  }
  for (const std::size_t c : floating_) {
    const std::string& v = values_[c];
    // std::to_chars: "nan", "-nan", "inf", "-inf"; every finite value starts with a digit or '-' digit
    const std::size_t i = !v.empty() && v[0] == '-' ? 1 : 0;
    if (i < v.size() && (v[i] == 'n' || v[i] == 'i')) {
      if (what != nullptr) {
        *what = columns_[c] + " = " + v;
      }
      return Result::kNonFinite;
    }
  }
  return Result::kFinite;
}

std::uint64_t StreamTracker::total_gaps() const {
  std::uint64_t n = 0;
  for (const auto& [k, s] : streams_) {
    n += s.gaps;
  }
  return n;
}

std::uint64_t StreamTracker::total_samples() const {
  std::uint64_t n = 0;
  for (const auto& [k, s] : streams_) {
    n += s.samples;
  }
  return n;
}

std::string StreamTracker::combined_digest() const {
  Digest d;
  for (const auto& [k, s] : streams_) {
    d.add(k.data(), k.size());
    const std::uint64_t v = s.digest.value();
    d.add(&v, sizeof v);
    d.add(&s.samples, sizeof s.samples);
  }
  return d.hex();
}

std::vector<std::string> Liveness::stale(std::int64_t now_ns) const {
  std::vector<std::string> out;
  for (const auto& [name, t] : last_) {
    if (now_ns - t > timeout_ns_) {
      out.push_back(name);
    }
  }
  return out;
}

}  // namespace lunar::monitor
