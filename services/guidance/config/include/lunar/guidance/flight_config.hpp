#pragma once
/// Loading of the flight computer's configuration files (deploy/flight/*.yaml) into the guidance
/// core's Config, field by field like scenarios: a bad or unknown field is one ConfigError line
/// "FILE: FIELD = VALUE: BOUND". Host code (yaml-cpp); the board gets its Config compiled in.
///
/// A file may name another as `base:` (a path relative to itself): the base is loaded first and
/// this file's fields override it (a mission file adds the landing site to a vehicle's file).

#include <map>
#include <string>

#include "lunar/guidance/config.hpp"

namespace lunar::guidance {

/// Loads and validates path (and its chain of bases).
Config load_flight_config(const std::string& path);

/// Parses YAML text over `base` (the defaults, or a base file's values); file names the text in
/// messages and anchors a `base:` path.
Config parse_flight_config(const std::string& yaml_text, const std::string& file, const Config& base = Config{});

/// The numeric fields a campaign may set in a flight configuration, by their path with the
/// campaign's "flight." prefix ("flight.vehicle.isp_s"), as cfg holds them.
std::map<std::string, double> flight_values(const Config& cfg);

}  // namespace lunar::guidance
