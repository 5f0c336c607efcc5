#include "lunar/bench/summary.hpp"

#include <cmath>
#include <sstream>

#include "lunar/common/errors.hpp"

namespace lunar::bench {

double real_time_factor(const RunSummary& s) {
  return s.run_wall_time_s > 0.0 ? s.sim_time_s / s.run_wall_time_s : 0.0;
}

void judge_run(RunSummary& s, const Scenario& sc) {
  if (s.verdict == Verdict::kFailed || s.verdict == Verdict::kAborted) {
    s.limits = check_limits(nullptr, sc.limits);
    return;
  }
  if (!s.touchdown || s.touchdown->reason != EndReason::kContact) {
    // No contact: the lander is up there because the flight computer aborted, or it never came
    // down (time limit, propellant gone).
    s.verdict = s.guidance_aborted ? Verdict::kAborted : Verdict::kNoTouchdown;
    s.limits = check_limits(s.touchdown ? &*s.touchdown : nullptr, sc.limits);
    return;
  }
  s.verdict = judge(*s.touchdown, sc.crash);
  s.limits = check_limits(&*s.touchdown, sc.limits);
}

int exit_code(const RunSummary& s, const std::string& expect_verdict) {
  if (s.verdict == Verdict::kFailed) {
    return kExitServiceFailed;
  }
  bool pass = verdict_name(s.verdict) == expect_verdict;
  for (const auto& l : s.limits) {
    pass = pass && l.pass;
  }
  return pass ? kExitOk : kExitLimitFailed;
}

namespace {
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json to_json(const RunSummary& s) {
  nlohmann::json j;
  j["schema_version"] = kSummarySchemaVersion;
  j["scenario"] = s.scenario;
  j["scenario_file"] = s.scenario_file;
  j["mode"] = s.mode;
  j["domain_id"] = s.domain_id;
  j["processes"] = nlohmann::json::array();
  for (const auto& p : s.processes) {
    j["processes"].push_back({{"name", p.name},
                              {"pid", p.pid},
                              {"exit_code", p.exit_code ? nlohmann::json(*p.exit_code) : nlohmann::json(nullptr)}});
  }
  j["secure"] = s.secure;
  j["hosts"] = s.hosts_file.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.hosts_file);
  j["sim_time_s"] = s.sim_time_s;
  j["wall_time_s"] = s.wall_time_s;
  j["run_wall_time_s"] = s.run_wall_time_s;
  j["real_time_factor"] = real_time_factor(s);
  j["steps"] = s.steps;
  j["overruns"] = s.overruns;
  j["verdict"] = verdict_name(s.verdict);
  j["limits"] = nlohmann::json::array();
  for (const auto& l : s.limits) {
    j["limits"].push_back({{"name", l.name}, {"limit", l.limit}, {"value", number_or_null(l.value)}, {"pass", l.pass}});
  }
  if (s.touchdown && s.touchdown->reason == EndReason::kContact) {
    const Touchdown& t = *s.touchdown;
    j["touchdown"] = {{"vertical_speed_mps", t.vertical_speed_mps},
                      {"horizontal_speed_mps", t.horizontal_speed_mps},
                      {"tilt_deg", t.tilt_deg},
                      {"miss_distance_m", t.miss_distance_m},
                      {"downrange_error_m", t.downrange_error_m},
                      {"crossrange_error_m", t.crossrange_error_m},
                      {"propellant_used_kg", t.propellant_used_kg},
                      {"propellant_left_kg", t.propellant_left_kg},
                      {"time_s", t.time_s}};
  } else {
    j["touchdown"] = nullptr;
  }
  if (s.touchdown) {
    // How the run ended, whatever the reason: the state a deterministic rerun must reproduce.
    const Touchdown& t = *s.touchdown;
    const char* reason = t.reason == EndReason::kContact     ? "contact"
                         : t.reason == EndReason::kTimeLimit ? "time_limit"
                                                             : "propellant_exhausted";
    j["end"] = {{"reason", reason},
                {"time_s", t.time_s},
                {"altitude_m", t.altitude_m},
                {"vertical_speed_mps", t.vertical_speed_mps},
                {"horizontal_speed_mps", t.horizontal_speed_mps},
                {"miss_distance_m", t.miss_distance_m},
                {"propellant_left_kg", t.propellant_left_kg}};
  } else {
    j["end"] = nullptr;
  }
  j["propellant_exhausted"] = s.touchdown ? s.touchdown->propellant_exhausted : false;
  j["digest"] = s.digest;
  j["samples"] = s.samples;
  j["gaps"] = s.gaps;
  j["non_finite_samples"] = s.non_finite;
  j["message"] = s.message;
  j["guidance_aborted"] = s.guidance_aborted;
  j["safe_mode_entries"] = s.safe_mode_entries ? nlohmann::json(*s.safe_mode_entries) : nlohmann::json(nullptr);
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  j["service_deaths"] = nlohmann::json::array();
  for (const auto& d : s.deaths) {
    j["service_deaths"].push_back({{"service", d.service},
                                   {"pid", d.pid},
                                   {"exit_code", d.exit_code},
                                   {"signal", d.exit_code > 128 ? nlohmann::json(d.exit_code - 128) : nullptr},
                                   {"sim_time_s", d.sim_time_s},
                                   {"detected_after_s", opt(d.detected_after_s)},
                                   {"since_heartbeat_s", opt(d.since_heartbeat_s)},
                                   {"action", d.action},
                                   {"new_pid", d.new_pid},
                                   {"segment", d.segment}});
  }
  j["recording_segments"] = nlohmann::json::array();
  for (const auto& g : s.segments) {
    // a segment cut short by its monitor's death has no digest: its counts are unknown, not 0
    const auto known = [&g](std::uint64_t v) { return g.complete ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["recording_segments"].push_back({{"segment", g.segment},
                                       {"file", g.file},
                                       {"complete", g.complete},
                                       {"samples", known(g.samples)},
                                       {"gaps", known(g.gaps)},
                                       {"before_first", known(g.before_first)},
                                       {"non_finite", known(g.non_finite)}});
  }
  j["out_dir"] = s.out_dir;
  return j;
}

std::string human_summary(const RunSummary& s) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(2);
  os << "=== " << s.scenario << " (" << s.mode << "): " << verdict_name(s.verdict);
  if (!s.message.empty()) {
    os << ": " << s.message;
  }
  os << "\n";
  os << "sim " << s.sim_time_s << " s in " << s.run_wall_time_s << " s wall (real-time factor " << real_time_factor(s)
     << "), " << s.steps << " steps; " << s.wall_time_s << " s with start-up and shut-down\n";
  if (s.touchdown && s.touchdown->reason == EndReason::kContact) {
    const Touchdown& t = *s.touchdown;
    os << "touchdown at t = " << t.time_s << " s: vertical " << t.vertical_speed_mps << " m/s, horizontal "
       << t.horizontal_speed_mps << " m/s, tilt " << t.tilt_deg << " deg\n";
    os << "miss " << t.miss_distance_m << " m (downrange " << t.downrange_error_m << " m, cross range "
       << t.crossrange_error_m << " m); propellant used " << t.propellant_used_kg << " kg, left "
       << t.propellant_left_kg << " kg" << (t.propellant_exhausted ? " (EXHAUSTED)" : "") << "\n";
  } else if (s.touchdown && s.touchdown->reason == EndReason::kPropellantExhausted) {
    os << "PROPELLANT EXHAUSTED at altitude " << s.touchdown->altitude_m << " m, t = " << s.touchdown->time_s << " s\n";
  } else if (s.touchdown) {
    os << "no touchdown: altitude " << s.touchdown->altitude_m << " m at t = " << s.touchdown->time_s << " s\n";
  }
  for (const auto& l : s.limits) {
    os << "limit " << l.name << " <= " << l.limit << ": " << l.value << " " << (l.pass ? "PASS" : "FAIL") << "\n";
  }
  if (s.non_finite > 0) {
    os << "the monitor recorded " << s.non_finite << " samples with a NaN or an infinity (digest.json, its log)\n";
  }
  for (const auto& d : s.deaths) {
    os << "service " << d.service << " pid " << d.pid << " died (exit " << d.exit_code << ") at t = " << d.sim_time_s
       << " s: " << d.action;
    if (d.action == "restarted") {
      os << " as pid " << d.new_pid;
    }
    if (d.detected_after_s) {
      os << ", seen " << *d.detected_after_s * 1e3 << " ms after the bench's SIGKILL";
    }
    os << "\n";
  }
  for (const auto& p : s.processes) {
    os << "process " << p.name << " pid " << p.pid << " exit "
       << (p.exit_code ? std::to_string(*p.exit_code) : std::string("-")) << "\n";
  }
  return os.str();
}

}  // namespace lunar::bench
