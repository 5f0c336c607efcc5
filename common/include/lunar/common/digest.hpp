#pragma once
/// Stream digest (FNV-1a, 64 bit) for comparing runs sample by sample.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace lunar {

/// Incremental FNV-1a 64-bit hash over bytes.
class Digest {
 public:
  void add(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001b3ULL;
    }
  }
  std::uint64_t value() const { return h_; }
  /// 16 hex digits.
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace lunar
