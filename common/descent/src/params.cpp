#include <cmath>
#include <numbers>
#include <sstream>

#include "lunar/common/errors.hpp"
#include "lunar/descent/descent.hpp"

namespace lunar::descent {
namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
/// bound() builds the message only on failure: validate() runs in every solution's set-up.
template <class Bound>
void require(bool ok, const char* field, double value, Bound bound) {
  if (!ok) {
    throw ConfigError(std::string(field) + " = " + num(value) + ": " + bound());
  }
}
struct Text {
  const char* s;
  std::string operator()() const { return s; }
};
}  // namespace

void validate(const Params& p) {
  require(std::isfinite(p.g_mps2) && p.g_mps2 > 0.0, "g_mps2", p.g_mps2, Text{"must be > 0"});
  require(std::isfinite(p.N_mps2) && p.N_mps2 > p.g_mps2, "N_mps2", p.N_mps2,
          [&] { return "must be > g_mps2 (" + num(p.g_mps2) + "): otherwise the turn never ends"; });
  require(std::isfinite(p.u0_mps) && p.u0_mps > 0.0, "u0_mps", p.u0_mps, Text{"must be > 0"});
  require(std::isfinite(p.alpha0_rad) && p.alpha0_rad > 0.0 && p.alpha0_rad < std::numbers::pi, "alpha0_deg",
          p.alpha0_rad * 180.0 / std::numbers::pi, Text{"must be in (0, 180)"});
  require(std::isfinite(p.y0_m) && p.y0_m >= 0.0, "y0_m", p.y0_m, Text{"must be >= 0"});
  require(std::isfinite(p.psi_rad) && std::fabs(p.psi_rad) < std::numbers::pi / 2.0, "psi_deg",
          p.psi_rad * 180.0 / std::numbers::pi, Text{"must be in (-90, 90)"});
  require(std::isfinite(p.radius_m) && p.radius_m > 0.0, "radius_m", p.radius_m, Text{"must be > 0"});
  require(std::isfinite(p.mu_m3ps2) && p.mu_m3ps2 >= 0.0, "mu_m3ps2", p.mu_m3ps2, Text{"must be >= 0 (0: g R^2)"});
}

const char* method_name(Method m) {
  switch (m) {
    case Method::kNumerical:
      return "numerical";
    case Method::kLambert:
      return "lambert";
    case Method::kConventional:
      return "conventional";
    case Method::kAdvanced:
      return "advanced";
  }
  return "?";
}

}  // namespace lunar::descent
