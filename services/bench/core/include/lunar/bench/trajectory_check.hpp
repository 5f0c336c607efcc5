#pragma once
/// The flown trajectory (OUT/trajectory.csv, the paper's variables at whole degrees of alpha)
/// against the descent library's numerical solution from the scenario's start state with the
/// guidance's open-loop thrust/mass: the `trajectory_error_pct` limit.

#include <string>

#include "lunar/bench/summary.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar::bench {

struct TrajectoryComparison {
  bool ok = false;  ///< false: no file, no rows, or no start state to compare with
  std::string message;
  int rows = 0;              ///< rows compared
  double error_pct = 0.0;    ///< largest column error in percent of that column's range
  std::string worst_column;  ///< where it occurs
  double worst_alpha_deg = 0.0;
};

/// Compares each column (t_s, u_mps, y_m, x_m, c_m) at every alpha of the file with the
/// numerical solution (constant g in paper mode, else central gravity); a column whose reference
/// range is zero (c_m at psi = 0) is measured against 1000 m, so 1 m there counts as 0.1 %.
TrajectoryComparison compare_trajectory(const Scenario& sc, const std::string& csv_file);

/// Adds the trajectory_error_pct limit (when the scenario sets it) to the summary from
/// OUT/trajectory.csv; a missing or unreadable file fails the limit (value NaN) and says why, and
/// so does a run whose monitor was restarted (more than one recording segment).
void judge_trajectory(RunSummary& s, const Scenario& sc);

}  // namespace lunar::bench
