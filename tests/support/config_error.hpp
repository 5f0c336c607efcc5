#pragma once
/// Test helper: the message of the ConfigError a call throws, for one EXPECT_EQ on it.

#include <string>

#include "lunar/common/errors.hpp"

namespace lunar::test {

/// What load() threw as a ConfigError, or "<no ConfigError>" when it returned (any other
/// exception goes on to the test, which then fails on it).
template <class Load>
std::string config_error_of(Load&& load) {
  try {
    (void)load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError>";
}

}  // namespace lunar::test
