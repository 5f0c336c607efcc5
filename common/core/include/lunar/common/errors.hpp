#pragma once
/// Error conventions (STYLE.md): LUNAR_ASSERT for broken invariants, ConfigError for bad input.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace lunar {

/// Bad user input (config file, CLI option, scenario field): thrown at load time only. The
/// message is one line naming the file, field, value and allowed range.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit codes shared by every executable of the bench.
enum ExitCode : int {
  kExitOk = 0,            ///< run completed and every limit passed
  kExitLimitFailed = 1,   ///< run completed with a limit failed
  kExitBadInput = 2,      ///< bad scenario, option or file
  kExitServiceFailed = 3  ///< a service failed or the run timed out
};

[[noreturn]] inline void assert_fail(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: internal invariant broken: %s\n", file, line, expr);
  std::abort();
}

}  // namespace lunar

/// Aborts with file and line when an internal invariant is broken (never for user input).
#define LUNAR_ASSERT(expr) ((expr) ? static_cast<void>(0) : ::lunar::assert_fail(#expr, __FILE__, __LINE__))
