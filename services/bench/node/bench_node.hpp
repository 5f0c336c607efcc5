#pragma once
/// lunar-bench run: launches the services as OS processes, supervises them over DDS, and
/// writes the run summary.

#include <string>

#include "lunar/bench/launcher.hpp"
#include "lunar/bench/summary.hpp"

namespace lunar::bench {

struct RunOptions {
  std::string scenario_file;
  bool realtime = false;
  bool inprocess = false;
  int domain_id = -1;
  std::string json_file;
  std::string out_dir;
  std::string profiles_file;
  std::string bin_dir;            ///< where the service executables are (default: next to lunar-bench)
  double discovery_timeout_s = 30.0;
  double run_timeout_s = 0.0;     ///< wall-clock limit of the run (0: derived from the scenario)
  bool progress = true;
};

/// Runs one scenario; returns the exit code (0, 1, 2, 3; see README).
int run_bench(const RunOptions& opts, ProcessLauncher& launcher);

}  // namespace lunar::bench
