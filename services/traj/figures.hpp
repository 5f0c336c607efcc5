#pragma once
/// The seed paper's Figs. 4-10 from the descent library, plotted with gnuplot (PNG and SVG).

#include <string>

#include "lunar/descent/descent.hpp"

namespace lunar::traj {

/// Writes OUT/data/*.dat, OUT/figures.gp and, by running gnuplot, OUT/fig*.png and OUT/fig*.svg.
/// base: the Table 1 parameters (N, g, u0, ...); tau: the advanced solution's tau. Returns 0, or
/// 3 when gnuplot failed (its message is printed).
int write_figures(const std::string& out_dir, const descent::Params& base, double tau);

}  // namespace lunar::traj
