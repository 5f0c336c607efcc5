#pragma once
/// What a service applied of its configuration, read back from the state it configured, written
/// to OUT/applied/SERVICE.json by the YAML paths of the fields ("vehicle.isp_s"), so a campaign
/// can check that every parameter it set reached the process it names.

#include <map>
#include <string>

#include "lunar/common/applied_file.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar {

/// The numeric fields of a loaded scenario by their YAML path (moon, vehicle, orbit, start, site,
/// sensors, handover, crash; booleans as 0/1).
std::map<std::string, double> scenario_values(const Scenario& sc);

}  // namespace lunar
