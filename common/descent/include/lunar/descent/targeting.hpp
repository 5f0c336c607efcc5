#pragma once
/// Targeting in the paper's trajectory space (Fig. 2): from the current state and the range to
/// the landing site, choose the thrust/mass N and the ignition point so that the gravity turn
/// reaches the terminal gate (altitude, speed) over the site; or say "too far: wait" (coast on)
/// or "too close: next orbit". No allocation, no exceptions.
///
/// Method: the integer tau of the advanced closed form that best matches one numerical prediction
/// is chosen; the candidate matrix over N x final pitch of that closed form (the trajectory
/// space) locates the gate and brackets N; the bracket is then closed on the numerical solution
/// with central gravity (TOMS 748: bounded, guaranteed-convergent), so the gate altitude holds to
/// the requested tolerance in the plant's world. The ignition point follows from the burn's
/// downrange.

#include <cstdint>

namespace lunar::descent {

struct TargetingConfig {
  double gate_altitude_m = 2000.0;   ///< altitude at the terminal gate
  double gate_speed_mps = 50.0;      ///< speed at the terminal gate (the burn's end)
  double altitude_tolerance = 0.01;  ///< relative, on the gate altitude
  double range_tolerance = 0.001;    ///< relative, on the downrange to the site
  int n_thrust = 50;                 ///< candidate matrix: N values over the engine's range
  int n_pitch = 20;                  ///< candidate matrix: final pitch angles, alpha0 down to 0
  int tau_min = 1;                   ///< integer taus tried when calibrating the closed form
  int tau_max = 3;
  double rtol = 1e-8;  ///< numerical predictor tolerance
};

struct TargetingInput {
  double altitude_m = 100e3;
  double speed_mps = 1633.0;
  double alpha_rad = 1.5707963267948966;
  double range_m = 500e3;     ///< downrange along the surface to the site
  double crossrange_m = 0.0;  ///< cross range to the site
  double N_min_mps2 = 0.5;    ///< thrust/mass range of the engine at the current mass
  double N_max_mps2 = 4.0;
  double g_mps2 = 1.623;  ///< surface gravity
  double radius_m = 1737.4e3;
  double mu_m3ps2 = 4.9028e12;  ///< central gravity of the predictor
};

enum class TargetingVerdict {
  kIgnite,      ///< ignite now: the burn ends at the gate over the site
  kWait,        ///< too far: coast wait_range_m, then ignite
  kNextOrbit,   ///< too close: the burn would overshoot; wait another orbit
  kUnreachable  ///< no N in the engine's range reaches the gate altitude
};

struct TargetingResult {
  TargetingVerdict verdict = TargetingVerdict::kUnreachable;
  double N_mps2 = 0.0;           ///< chosen thrust/mass
  double psi_rad = 0.0;          ///< crossing angle toward the site
  double burn_range_m = 0.0;     ///< downrange covered by the burn to the gate
  double wait_range_m = 0.0;     ///< range to coast before ignition (kWait)
  double gate_altitude_m = 0.0;  ///< predicted altitude at the gate (numerical, central gravity)
  double gate_alpha_rad = 0.0;   ///< predicted pitch angle at the gate
  double time_to_gate_s = 0.0;   ///< burn duration
  double tau_effective = 0.0;    ///< tau of the closed form that matches the numerical prediction
  int numerical_evaluations = 0;
  const char* reason = "";
};

const char* verdict_name(TargetingVerdict v);

TargetingResult target(const TargetingInput& in, const TargetingConfig& cfg) noexcept;

}  // namespace lunar::descent
