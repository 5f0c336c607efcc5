#pragma once
/// Counts every operator new of the test binary that includes it (include from exactly one
/// translation unit: it replaces the global allocation functions).
#include <atomic>
#include <cstdlib>
#include <new>

namespace lunar::test {
inline std::atomic<long> g_allocations{0};
}  // namespace lunar::test

// The replacement operators below pair malloc with free on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  lunar::test::g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
