#pragma once
/// lunar-bench run: the DDS adapter of the bench core. Launches the services as OS processes,
/// supervises them over DDS (lunar::bench::run_supervised), and writes the run summary.

#include "lunar/bench/launcher.hpp"
#include "lunar/bench/run.hpp"

namespace lunar::bench {

/// Runs one scenario; returns the exit code (0, 1, 2, 3; see README).
int run_bench(const RunOptions& opts, ProcessLauncher& launcher);

/// The folder of DDS Security's files for --secure: given_dir (--security-dir) when not empty,
/// else OUT/security, made by deploy/security/make-security.sh unless every file is there
/// (absolute). Throws ConfigError naming the file that is missing, or the script's failure and
/// its log (OUT/logs/security.log).
std::string prepare_security(const std::string& given_dir, const std::string& out_dir, ProcessLauncher& launcher);

}  // namespace lunar::bench
