#include "lunar/bench/campaign.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "../../support/config_error.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar::bench {
namespace {

const std::string kDeploy = std::string(LUNAR_SOURCE_DIR) + "/deploy/campaigns";

Campaign parse(const std::string& text) {
  return parse_campaign(text, "test.yaml", kDeploy);
}

std::string error_of(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kBase = "name: t\nbase: ../scenarios/terminal-gate.yaml\n";

TEST(CampaignTest, BadFilesSayTheFileTheFieldTheValueAndTheBound) {
  // found by fuzz.config_parse: a path with a line break quoted in the bound, in two lines
  const std::string two_lines = error_of("name: t\nbase: \"../scenarios/termi\\nal-gate.yaml\"\n");
  EXPECT_EQ(two_lines.find('\n'), std::string::npos) << two_lines;
  EXPECT_NE(two_lines.find("base = ../scenarios/termi\\nal-gate.yaml: no such scenario file"), std::string::npos)
      << two_lines;
  // a key that is not a name, at the top and in a list's entry: the file's error, with its line
  EXPECT_EQ(error_of(std::string(kBase) + "? [a]\n: 1\n"),
            "test.yaml: <key at line 3> = <a list>: a field's name must be a scalar");
  EXPECT_EQ(error_of(std::string(kBase) + "sweep:\n  - {? [x] : 1}\n"),
            "test.yaml: sweep[0].<key at line 4> = <a list>: a field's name must be a scalar");
  EXPECT_EQ(error_of("name: ../x\nbase: ../scenarios/terminal-gate.yaml\n").rfind("test.yaml: name = ../x: must be", 0),
            0u);
  EXPECT_NE(error_of("name: t\nbase: nope.yaml\n").find("base = nope.yaml: no such scenario file"), std::string::npos);
  // a folder as the campaign file (it opens, and reads empty)
  EXPECT_EQ(test::config_error_of([] { return load_campaign(std::string(LUNAR_SOURCE_DIR) + "/deploy/campaigns"); }),
            std::string(LUNAR_SOURCE_DIR) + "/deploy/campaigns: cannot open the campaign file: it is a folder");
  EXPECT_NE(error_of(std::string(kBase) + "runs: 0\n").find("runs = 0: must be in [1, 100000]"), std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "runs: 2.5\n").find("runs = 2.5: must be a whole number"), std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "sweep:\n  - {field: vehicle.isp_s, values: [300, x]}\n")
                .find("sweep[0].values[1] = x: must be a number"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "sweep:\n  - {field: limits.tilt_deg, values: [1]}\n")
                .find("sweep[0].field = limits.tilt_deg: its section must be one of"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "dispersions:\n  - {field: vehicle.isp_s, dist: gauss, sigma: 1}\n")
                .find("dispersions[0].dist = gauss: must be one of normal, truncated_normal, uniform"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "dispersions:\n  - {field: vehicle.isp_s, dist: uniform, min: 2, max: 1}\n")
                .find("dispersions[0].max = 1: must be > min (2)"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) +
                     "dispersions:\n  - {field: vehicle.isp_s, dist: truncated_normal, sigma: 1, min: 400, max: 401}\n")
                .find("must keep at least 0.001"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "dispersions:\n  - {field: vehicle.isp_s, dist: normal, sigma: 1, mu: 3}\n")
                .find("dispersions[0].mu = 3: unknown field"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "pass: {no_safe_mode: maybe}\n").find("pass.no_safe_mode = maybe"),
            std::string::npos);
  // no sigma is no dispersion: an error, not a campaign of identical runs
  EXPECT_NE(error_of(std::string(kBase) + "dispersions:\n  - {field: vehicle.isp_s, dist: normal}\n")
                .find("dispersions[0].sigma = <missing>: must be given (> 0)"),
            std::string::npos);
  // a flight field the flight computer does not report back could never be checked as applied
  EXPECT_NE(error_of(std::string(kBase) + "sweep:\n  - {field: flight.guidance.hold_altitude_m, values: [20]}\n")
                .find("sweep[0].field = flight.guidance.hold_altitude_m: is not a flight configuration field a "
                      "campaign may set (flight."),
            std::string::npos);
  // A field the scenario does not have: the resolved scenario's own error, with the run's values.
  const std::string typo = error_of(std::string(kBase) +
                                    "dispersions:\n  - {field: vehicle.isp_ss, dist: "
                                    "uniform, min: 1, max: 2}\n");
  EXPECT_NE(typo.find("vehicle.isp_ss"), std::string::npos) << typo;
  EXPECT_NE(typo.find("unknown field"), std::string::npos) << typo;
  // A draw out of a field's bounds, found before any run: the scenario's bound and the run's value.
  const std::string negative = error_of(std::string(kBase) +
                                        "runs: 50\ndispersions:\n  - {field: "
                                        "vehicle.isp_s, dist: normal, mean: 1, sigma: 5}\n");
  EXPECT_NE(negative.find("vehicle.isp_s"), std::string::npos) << negative;
  EXPECT_NE(negative.find("(the run's vehicle.isp_s = -"), std::string::npos) << negative;
  EXPECT_NE(error_of(std::string(kBase) + "runs: 1000\nsweep:\n  - {field: vehicle.isp_s, values: [" +
                     [] {
                       std::string v;
                       for (int i = 0; i < 101; ++i) v += (i ? ", " : "") + std::to_string(300 + i % 20);
                       return v;
                     }() +
                     "]}\n")
                .find("runs = 101000 runs in all: at most 100000"),
            std::string::npos);
  // a lower bound of the caller's (the fuzz target's) counts every case and sweep point too
  const std::string two_points =
      std::string(kBase) + "runs: 40\nsweep:\n  - {field: vehicle.isp_s, values: [300, 310]}\n";
  std::string lowered = "(no error)";
  try {
    (void)parse_campaign(two_points, "test.yaml", kDeploy, nullptr, 64);
  } catch (const ConfigError& e) {
    lowered = e.what();
  }
  EXPECT_NE(lowered.find("runs = 80 runs in all: at most 64"), std::string::npos) << lowered;
  EXPECT_EQ(error_of(two_points), "(no error)");
}

TEST(CampaignTest, RunsAreEverySweepCombinationTimesTheSamplesTheFirstSweepOutermost) {
  const Campaign c = parse(std::string(kBase) +
                           "runs: 2\nsweep:\n  - {field: vehicle.max_thrust_N, values: [6000, 6500]}\n"
                           "  - {field: vehicle.isp_s, values: [300, 310, 320]}\n");
  const std::vector<RunPlan> runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 12u);
  // the validation's own plan, kept for the runner, is the same
  std::vector<RunPlan> kept;
  (void)parse_campaign(std::string(kBase) +
                           "runs: 2\nsweep:\n  - {field: vehicle.max_thrust_N, values: [6000, 6500]}\n"
                           "  - {field: vehicle.isp_s, values: [300, 310, 320]}\n",
                       "test.yaml", kDeploy, &kept);
  ASSERT_EQ(kept.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(kept[i].scenario_yaml, runs[i].scenario_yaml);
  }
  EXPECT_EQ(runs[0].id, "0000");
  EXPECT_EQ(runs[11].id, "0011");
  const auto value = [](const RunPlan& r, const std::string& f) {
    for (const auto& [k, v] : r.params) {
      if (k == f) return v;
    }
    return std::nan("");
  };
  EXPECT_EQ(value(runs[0], "vehicle.max_thrust_N"), 6000.0);
  EXPECT_EQ(value(runs[1], "vehicle.isp_s"), 300.0);  // the second sample of the same point
  EXPECT_EQ(value(runs[2], "vehicle.isp_s"), 310.0);
  EXPECT_EQ(value(runs[6], "vehicle.max_thrust_N"), 6500.0);
  EXPECT_EQ(value(runs[11], "vehicle.isp_s"), 320.0);
  std::set<std::uint64_t> seeds;
  for (const RunPlan& r : runs) {
    seeds.insert(r.seed);
    // the resolved scenario flies what the plan says
    const Scenario sc = parse_scenario(r.scenario_yaml, "run");
    EXPECT_EQ(sc.vehicle.max_thrust_N, value(r, "vehicle.max_thrust_N"));
    EXPECT_EQ(sc.vehicle.isp_s, value(r, "vehicle.isp_s"));
    EXPECT_EQ(sc.seed, r.seed);
    EXPECT_EQ(sc.name, "t-" + r.id);
    EXPECT_TRUE(r.flight_yaml.empty());  // nothing of the flight computer's changed
    EXPECT_EQ(sc.flight_file.front(), '/') << sc.flight_file;
  }
  EXPECT_EQ(seeds.size(), runs.size());  // every run its own noise and handover draw
}

TEST(CampaignTest, DrawsAreDeterministicInTheSeedWithinTheirBoundsAndReallyInTheScenario) {
  const std::string text = std::string(kBase) +
                           "seed: 7\nruns: 400\ndispersions:\n"
                           "  - {field: vehicle.isp_s, dist: normal, sigma: 2}\n"
                           "  - {field: vehicle.dry_mass_kg, dist: uniform, delta: 10}\n"
                           "  - {field: start.altitude_m, dist: truncated_normal, sigma: 30, min: 1480, max: 1600}\n"
                           "  - {field: sensors.altimeter_bias_m, dist: uniform, min: -1, max: 1}\n";
  const std::vector<RunPlan> a = plan_runs(parse(text));
  const std::vector<RunPlan> b = plan_runs(parse(text));
  ASSERT_EQ(a.size(), 400u);
  double sum = 0.0;
  double sum2 = 0.0;
  double mass_lo = 1e9;
  double mass_hi = -1e9;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].scenario_yaml, b[i].scenario_yaml);
    const Scenario sc = parse_scenario(a[i].scenario_yaml, "run");
    ASSERT_EQ(a[i].params.size(), 4u);
    // every declared dispersion is in the scenario the run flies, to the last digit
    EXPECT_EQ(sc.vehicle.isp_s, a[i].params[0].second);
    EXPECT_EQ(sc.vehicle.dry_mass_kg, a[i].params[1].second);
    EXPECT_EQ(sc.start.altitude_m, a[i].params[2].second);
    EXPECT_EQ(sc.sensors.altimeter_bias_m, a[i].params[3].second);
    sum += sc.vehicle.isp_s;
    sum2 += sc.vehicle.isp_s * sc.vehicle.isp_s;
    mass_lo = std::min(mass_lo, sc.vehicle.dry_mass_kg);
    mass_hi = std::max(mass_hi, sc.vehicle.dry_mass_kg);
    EXPECT_GE(sc.start.altitude_m, 1480.0);
    EXPECT_LE(sc.start.altitude_m, 1600.0);
    EXPECT_GE(sc.sensors.altimeter_bias_m, -1.0);
    EXPECT_LE(sc.sensors.altimeter_bias_m, 1.0);
  }
  const double mean = sum / 400.0;
  const double sd = std::sqrt(sum2 / 400.0 - mean * mean);
  EXPECT_NEAR(mean, 320.0, 3.0 * 2.0 / std::sqrt(400.0));  // around the base scenario's value
  EXPECT_NEAR(sd, 2.0, 0.3);
  EXPECT_GT(mass_lo, 690.0);
  EXPECT_LT(mass_hi, 710.0);
  EXPECT_LT(mass_lo, 692.0);  // the uniform draw spans its range
  EXPECT_GT(mass_hi, 708.0);
  // another master seed, other draws
  std::string other = text;
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  EXPECT_NE(plan_runs(parse(other))[0].scenario_yaml, a[0].scenario_yaml);
}

TEST(CampaignTest, FaultCasesAreTheOutermostDimensionEachRunFlyingItsOwn) {
  const Campaign c =
      parse(std::string(kBase) +
            "runs: 2\nfaults:\n  - {type: imu_bias_jump, t_s: 5, gyro_dph: 1}\n"
            "cases:\n  - {name: none}\n"
            "  - {name: thrust-loss, faults: [{type: thrust_loss, t_s: 20, duration_s: 5, fraction: 0.2}]}\n");
  const std::vector<RunPlan> runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].case_name, "none");
  EXPECT_EQ(runs[1].case_name, "none");
  EXPECT_EQ(runs[2].case_name, "thrust-loss");
  const Scenario none = parse_scenario(runs[1].scenario_yaml, "run");
  const Scenario loss = parse_scenario(runs[3].scenario_yaml, "run");
  ASSERT_EQ(none.faults.size(), 1u);  // the campaign's own fault, in every run
  EXPECT_EQ(none.faults[0].type, "imu_bias_jump");
  ASSERT_EQ(loss.faults.size(), 2u);
  EXPECT_EQ(loss.faults[1].type, "thrust_loss");
  EXPECT_EQ(loss.faults[1].fraction, 0.2);
  EXPECT_NE(error_of(std::string(kBase) + "cases:\n  - {name: a}\n  - {name: a}\n")
                .find("cases[1].name = a: names two cases"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "cases:\n  - {name: a, faults: [{type: meteor, t_s: 1}]}\n").find("meteor"),
            std::string::npos);
}

TEST(CampaignTest, TheCrossingAngleTurnsTheStartHeadingAwayFromTheSite) {
  const Campaign c = parse(std::string(kBase) + "sweep:\n  - {field: psi_deg, values: [0, 5, -10]}\n");
  const std::vector<RunPlan> runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 3u);
  // terminal-gate: start (0, 0), site (0, 0.04) due east
  EXPECT_NEAR(parse_scenario(runs[0].scenario_yaml, "r").start.heading_deg, 90.0, 1e-9);
  EXPECT_NEAR(parse_scenario(runs[1].scenario_yaml, "r").start.heading_deg, 85.0, 1e-9);
  EXPECT_NEAR(parse_scenario(runs[2].scenario_yaml, "r").start.heading_deg, 100.0, 1e-9);
  EXPECT_NE(error_of(std::string(kBase) + "dispersions:\n  - {field: psi_deg, dist: normal, mean: 0, sigma: 1}\n")
                .find("swept, not dispersed"),
            std::string::npos);
  const std::string orbit =
      error_of("name: t\nbase: ../scenarios/nominal.yaml\nsweep:\n  - {field: psi_deg, values: [1]}\n");
  EXPECT_NE(orbit.find("needs start.lat_deg"), std::string::npos) << orbit;
}

TEST(CampaignTest, ASiteOrAFlightFieldGivesTheRunAFlightConfigurationOverlay) {
  const Campaign c = parse(std::string(kBase) +
                           "sweep:\n  - {field: site.lon_deg, values: [0.04, 0.05]}\n"
                           "dispersions:\n  - {field: flight.vehicle.isp_s, dist: uniform, min: 318, max: 322}\n");
  const std::vector<RunPlan> runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 2u);
  const YAML::Node f = YAML::Load(runs[1].flight_yaml);
  EXPECT_EQ(f["base"].as<std::string>(), std::string(LUNAR_SOURCE_DIR) + "/deploy/flight/terminal-gate.yaml");
  EXPECT_EQ(f["site"]["lon_deg"].as<double>(), 0.05);
  EXPECT_EQ(f["vehicle"]["isp_s"].as<double>(), runs[1].params[1].second);
  const Scenario sc = parse_scenario(runs[1].scenario_yaml, "/x/runs/0001/scenario.yaml");
  EXPECT_EQ(sc.flight_file, "/x/runs/0001/flight.yaml");
  EXPECT_EQ(sc.site.lon_deg, 0.05);
  EXPECT_EQ(sc.vehicle.isp_s, 320.0);  // the truth's Isp is the base scenario's: only the model changed
}

nlohmann::json summary(const std::string& verdict, double vz, bool vz_pass, double prop_left) {
  return {
      {"verdict", verdict},
      {"message", ""},
      {"gaps", 0},
      {"limits", {{{"name", "vertical_speed_mps"}, {"limit", 2.0}, {"value", vz}, {"pass", vz_pass}}}},
      {"touchdown", {{"vertical_speed_mps", vz}, {"horizontal_speed_mps", 0.1}, {"propellant_left_kg", prop_left}}}};
}

TEST(CampaignTest, ARunIsJudgedOnEveryCriterionAndABrokenRunIsAnErrorWithItsReason) {
  const Campaign c = parse(std::string(kBase) + "pass: {propellant_margin_kg: 50, no_safe_mode: true}\n");
  const RunPlan p = plan_runs(c)[0];
  const nlohmann::json digest = {{"guidance", {{"safe_mode_entries", 0}}}};
  RunResult r = judge_run(c, p, 0, summary("landed", 1.1, true, 200), digest, "", 3.0);
  EXPECT_EQ(r.status, "pass");
  EXPECT_TRUE(r.failures.empty());

  r = judge_run(c, p, 1, summary("landed", 2.31, false, 20), {{"guidance", {{"safe_mode_entries", 2}}}}, "", 3.0);
  EXPECT_EQ(r.status, "fail");
  ASSERT_EQ(r.failures.size(), 3u);
  EXPECT_EQ(r.failures[0], "vertical_speed_mps = 2.31: limit 2");
  EXPECT_EQ(r.failures[1], "propellant_left_kg = 20: margin 50");
  EXPECT_EQ(r.failures[2], "safe_mode_entries = 2: must be 0");

  nlohmann::json gappy = summary("landed", 1.0, true, 200);
  gappy["gaps"] = 3;
  r = judge_run(c, p, 0, gappy, digest, "", 3.0);
  EXPECT_EQ(r.status, "fail");
  EXPECT_EQ(r.failures.at(0), "recording gaps = 3: must be 0");

  r = judge_run(c, p, 1, summary("crashed", 4.0, false, 200), digest, "", 3.0);
  EXPECT_EQ(r.failures.at(0), "verdict crashed: expected landed");

  // the monitor restarted mid-run: two segments; the newest segment's digest says no safe mode,
  // but it saw only part of the flight
  nlohmann::json restarted = summary("landed", 1.0, true, 200);
  restarted["recording_segments"] = {{{"segment", 0}, {"complete", false}}, {{"segment", 1}, {"complete", true}}};
  r = judge_run(c, p, 0, restarted, digest, "", 3.0);
  EXPECT_EQ(r.status, "fail");
  ASSERT_EQ(r.failures.size(), 2u);
  EXPECT_EQ(r.failures[0],
            "recording segments = 2: must be 1 (the monitor was restarted: what was written between its segments is "
            "lost)");
  EXPECT_EQ(r.failures[1],
            "safe_mode_entries: unknown: the monitor was restarted, and each of its segments saw only part of the "
            "flight (no_safe_mode asked)");

  nlohmann::json failed = summary("failed", 0, true, 0);
  failed["message"] = "lunar-imu exited with code 134";
  r = judge_run(c, p, 3, failed, digest, "", 3.0);
  EXPECT_EQ(r.status, "error");
  EXPECT_EQ(r.error, "the run failed: lunar-imu exited with code 134");
  r = judge_run(c, p, 137, nullptr, nullptr, "hung: no end after 300 s", 3.0);
  EXPECT_EQ(r.status, "error");
  EXPECT_EQ(r.error, "hung: no end after 300 s");
  r = judge_run(c, p, 1, nullptr, nullptr, "", 3.0);
  EXPECT_EQ(r.error, "the bench wrote no run summary (exit code 1)");

  // result.json round trip (--resume)
  r = judge_run(c, p, 1, summary("landed", 2.31, false, 20), digest, "", 3.5);
  const RunResult back = result_from_json(result_to_json(r));
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.failures, r.failures);
  EXPECT_EQ(back.params, r.params);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.touchdown, r.touchdown);
}

TEST(CampaignTest, EveryParameterMustReachTheServiceThatAppliesIt) {
  const Campaign c = parse(std::string(kBase) +
                           "dispersions:\n  - {field: vehicle.isp_s, dist: normal, sigma: 1}\n"
                           "  - {field: sensors.altimeter_bias_m, dist: uniform, min: -1, max: 1}\n"
                           "  - {field: flight.vehicle.isp_s, dist: normal, mean: 320, sigma: 1}\n"
                           "  - {field: handover.position_sigma_m, dist: uniform, min: 1, max: 2}\n");
  const RunPlan p = plan_runs(c)[0];
  EXPECT_EQ(applying_service("vehicle.isp_s"), "plant");
  EXPECT_EQ(applying_service("sensors.altimeter_bias_m"), "imu");
  EXPECT_EQ(applying_service("flight.vehicle.isp_s"), "guidance");
  EXPECT_EQ(applying_service("handover.position_sigma_m"), "");
  const nlohmann::json digest = {{"guidance", {{"safe_mode_entries", 0}}}};
  nlohmann::json applied = {{"plant", {{"vehicle.isp_s", p.params[0].second}}},
                            {"imu", {{"sensors.altimeter_bias_m", p.params[1].second}}},
                            {"guidance", {{"flight.vehicle.isp_s", p.params[2].second}}}};
  RunResult r = judge_run(c, p, 0, summary("landed", 1.0, true, 300), digest, "", 1.0);
  check_applied(p, applied, r);
  EXPECT_EQ(r.status, "pass") << (r.failures.empty() ? "" : r.failures[0]);
  // a value the service derives back from its state, rounding included (|r| - R: 1e-10 m)
  applied["plant"]["vehicle.isp_s"] = p.params[0].second + 2e-10;
  r = judge_run(c, p, 0, summary("landed", 1.0, true, 300), digest, "", 1.0);
  check_applied(p, applied, r);
  EXPECT_EQ(r.status, "pass") << (r.failures.empty() ? "" : r.failures[0]);
  // a service that flew its own value, and one that said nothing: both fail the run, by name
  applied["plant"]["vehicle.isp_s"] = 320.0;
  applied.erase("imu");
  r = judge_run(c, p, 0, summary("landed", 1.0, true, 300), digest, "", 1.0);
  check_applied(p, applied, r);
  EXPECT_EQ(r.status, "fail");
  ASSERT_EQ(r.failures.size(), 2u);
  EXPECT_NE(r.failures[0].find("vehicle.isp_s = "), std::string::npos);
  EXPECT_NE(r.failures[0].find("not applied: plant applied 320"), std::string::npos) << r.failures[0];
  EXPECT_NE(r.failures[1].find("not applied: imu does not report it (no out/applied/imu.json)"), std::string::npos)
      << r.failures[1];
}

TEST(CampaignTest, ReportsCountEveryRunAndEscapeWhatTheyShow) {
  const Campaign c = parse(std::string(kBase) +
                           "runs: 3\ndispersions:\n  - {field: vehicle.isp_s, dist: normal, "
                           "sigma: 1}\n");
  const std::vector<RunPlan> plans = plan_runs(c);
  const nlohmann::json digest = {{"guidance", {{"safe_mode_entries", 0}}}};
  std::vector<RunResult> results = {
      judge_run(c, plans[0], 0, summary("landed", 1.0, true, 300), digest, "", 2.0),
      judge_run(c, plans[1], 1, summary("landed", 2.5, false, 300), digest, "", 2.0),
      judge_run(c, plans[2], 3, nullptr, nullptr, "the bench died: <signal> & \"core\"", 2.0)};
  const std::string x = junit_xml(c, results, 6.0);
  EXPECT_NE(x.find("<testsuites name=\"lunar-bench campaign t\" tests=\"3\" failures=\"1\" errors=\"1\""),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<failure message=\"vertical_speed_mps = 2.5: limit 2\" type=\"criterion\">"), std::string::npos);
  EXPECT_NE(x.find("<error message=\"the bench died: &lt;signal&gt; &amp; &quot;core&quot;\""), std::string::npos);
  EXPECT_EQ(x.find("<signal>"), std::string::npos);
  const std::string csv = runs_csv(c, results);
  EXPECT_EQ(
      csv.substr(0, csv.find('\n')),
      "run,seed,vehicle.isp_s,status,verdict,touchdown.vertical_speed_mps,touchdown.horizontal_speed_mps,"
      "touchdown.tilt_deg,touchdown.miss_distance_m,touchdown.downrange_error_m,touchdown.crossrange_error_m,"
      "touchdown.propellant_left_kg,touchdown.time_s,limit.vertical_speed_mps,end.reason,end.time_s,end.altitude_m,"
      "end.vertical_speed_mps,end.miss_distance_m,gaps,safe_mode_entries,wall_time_s,reason");
  EXPECT_NE(csv.find(",error,,"), std::string::npos);
  EXPECT_NE(csv.find("\"the bench died: <signal> & \"\"core\"\"\""), std::string::npos) << csv;
  const std::string html = report_html(c, results, {{"a <plot>", "<svg></svg>"}}, 6.0);
  EXPECT_NE(html.find("a &lt;plot&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<signal>"), std::string::npos);
  // the worst first: the error, then the failure
  EXPECT_LT(html.find(">0002</a>"), html.find(">0001</a>"));
  EXPECT_LT(html.find(">0001</a>"), html.find(">0000</a>"));
  EXPECT_EQ(xml_escape(std::string("a\x01") + "b"), "a?b");
}

}  // namespace
}  // namespace lunar::bench
