#pragma once
/// OUT/applied/SERVICE.json: what a service applied of its configuration, read back from the state
/// it configured, by the YAML paths of the fields ("vehicle.isp_s"), so a campaign can check that
/// every parameter it set reached the process it names. Host code (here, not in lunar::common,
/// so the flight computer writes it without the scenario's library).

#include <map>
#include <string>

namespace lunar {

/// Writes OUT/applied/SERVICE.json: {"service": SERVICE, "values": {PATH: VALUE, ...}} (a
/// temporary renamed into place; a value that is not finite is null). Returns "" or why it could
/// not (the caller logs it). Nothing is written when out_dir is empty.
std::string write_applied(const std::string& out_dir, const std::string& service,
                          const std::map<std::string, double>& values);

}  // namespace lunar
