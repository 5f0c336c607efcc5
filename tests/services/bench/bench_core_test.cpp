#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "lunar/bench/flight.hpp"
#include "lunar/bench/inprocess.hpp"
#include "lunar/bench/launcher.hpp"
#include "lunar/bench/summary.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"

namespace lunar::bench {
namespace {

TEST(SummaryTest, JsonHasTheStableSchema) {
  RunSummary s;
  s.scenario = "x";
  s.mode = "lockstep";
  s.processes = {{"plant", 42, 0}, {"imu", 43, std::nullopt}};
  s.sim_time_s = 10.0;
  s.wall_time_s = 3.0;
  s.run_wall_time_s = 2.0;
  s.steps = 2000;
  Touchdown td;
  td.vertical_speed_mps = 0.5;
  s.touchdown = td;
  Scenario sc;
  sc.limits.vertical_speed_mps = 1.0;
  s.verdict = Verdict::kLanded;
  judge_run(s, sc);
  const auto j = to_json(s);
  for (const char* key : {"processes", "sim_time_s", "wall_time_s", "real_time_factor", "steps", "verdict", "limits",
                          "touchdown", "schema_version", "digest", "end", "gaps", "non_finite_samples"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["verdict"], "landed");
  EXPECT_DOUBLE_EQ(j["real_time_factor"].get<double>(), 5.0);
  EXPECT_EQ(j["processes"][0]["pid"], 42);
  EXPECT_TRUE(j["processes"][1]["exit_code"].is_null());
  EXPECT_EQ(j["secure"], false);
  EXPECT_TRUE(j["hosts"].is_null());
  s.secure = true;
  s.hosts_file = "deploy/hosts/netns-example.yaml";
  EXPECT_EQ(to_json(s)["secure"], true);
  EXPECT_EQ(to_json(s)["hosts"], "deploy/hosts/netns-example.yaml");
  for (const char* key :
       {"vertical_speed_mps", "horizontal_speed_mps", "tilt_deg", "miss_distance_m", "downrange_error_m",
        "crossrange_error_m", "propellant_used_kg", "propellant_left_kg", "time_s"}) {
    EXPECT_TRUE(j["touchdown"].contains(key)) << key;
  }
  EXPECT_EQ(j["limits"][0]["name"], "vertical_speed_mps");
  EXPECT_EQ(j["limits"][0]["pass"], true);
  EXPECT_EQ(exit_code(s), kExitOk);
}

TEST(SummaryTest, ExitCodesFollowVerdictAndLimits) {
  Scenario sc;
  sc.limits.vertical_speed_mps = 1.0;
  RunSummary s;
  Touchdown td;
  td.vertical_speed_mps = 1.5;  // lands (crash envelope 3 m/s) but fails the limit
  s.touchdown = td;
  s.verdict = Verdict::kLanded;
  judge_run(s, sc);
  EXPECT_EQ(s.verdict, Verdict::kLanded);
  EXPECT_EQ(exit_code(s), kExitLimitFailed);
  RunSummary none;
  none.verdict = Verdict::kLanded;
  judge_run(none, sc);
  EXPECT_EQ(none.verdict, Verdict::kNoTouchdown);
  EXPECT_TRUE(to_json(none)["touchdown"].is_null());
  EXPECT_EQ(exit_code(none), kExitLimitFailed);
  RunSummary failed;
  failed.verdict = Verdict::kFailed;
  judge_run(failed, sc);
  EXPECT_EQ(exit_code(failed), kExitServiceFailed);
}

TEST(LauncherTest, StopAllTerminatesThenKillsWhatIgnoresSigterm) {
  FakeLauncher l;
  std::string err;
  const pid_t a = l.spawn({"a"}, "/dev/null", err);
  const pid_t b = l.spawn({"b"}, "/dev/null", err);
  l.exit(a, 3);                 // already dead
  l.exit_on_terminate = false;  // b ignores SIGTERM
  const auto codes = stop_all(l, {a, b}, 0.05);
  EXPECT_EQ(codes.at(a), 3);
  EXPECT_EQ(codes.at(b), 137);
  EXPECT_EQ(l.terminated, std::vector<pid_t>{b});
  EXPECT_EQ(l.killed, std::vector<pid_t>{b});
}

TEST(LauncherTest, PosixLauncherRunsAndReapsARealProcess) {
  PosixLauncher l;
  std::string err;
  const auto wait_exit = [&](pid_t pid) {
    for (int i = 0; i < 500; ++i) {
      if (auto c = l.poll(pid)) {
        return *c;
      }
      usleep(10000);
    }
    return -1;
  };
  const pid_t p = l.spawn({"/bin/sh", "-c", "exit 7"}, "/dev/null", err);
  ASSERT_GT(p, 0) << err;
  EXPECT_EQ(wait_exit(p), 7);
  const pid_t s = l.spawn({"/bin/sleep", "30"}, "/dev/null", err);
  ASSERT_GT(s, 0) << err;
  EXPECT_EQ(stop_all(l, {s}, 5.0).at(s), 128 + 15);  // SIGTERM ends it
  const pid_t q = l.spawn({"/nonexistent/binary"}, "/dev/null", err);
  if (q > 0) {
    EXPECT_EQ(wait_exit(q), 127);  // glibc posix_spawn reports exec failure as 127
  } else {
    EXPECT_FALSE(err.empty());
  }
}

TEST(LauncherTest, OrphanSharedMemoryAndDeadPortsAreRemovedButNotWhatIsInUseWasThereBeforeOrIsAnotherDomains) {
  const auto dir = std::filesystem::temp_directory_path() / ("lunar_shm_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto touch = [&](const std::string& n) { std::ofstream(dir / n) << "x"; };
  touch("fastrtps_old");       // present before the run
  touch("fastrtps_port8165");  // a dead port of domain 3 from before the run
  touch("sem.fastrtps_port8167_mutex");
  const auto before = list_dds_shm(dir.string());
  touch("fastrtps_orphan");  // left by a killed participant
  touch("fast_datasharing_orphan");
  touch("fastrtps_busy");  // held open by a live process (this one)
  touch("unrelated_file");
  // Domain 3's ports are 8150-8399: its own port's files go, another domain's stay (a bench
  // beside this one opens its port mutex only while it attaches).
  touch("fastrtps_port8161");
  touch("fastrtps_port8161_el");
  touch("sem.fastrtps_port8161_mutex");
  touch("sem.fastrtps_port8400_mutex");  // domain 4's first port
  touch("sem.fastrtps_port8149_mutex");  // domain 2's last
  // A live port of domain 3: its segment held open (by this process), its mutex not.
  touch("fastrtps_port8169");
  touch("sem.fastrtps_port8169_mutex");
  std::ifstream busy(dir / "fastrtps_busy");
  ASSERT_TRUE(busy.is_open());
  std::ifstream live_port(dir / "fastrtps_port8169");
  ASSERT_TRUE(live_port.is_open());
  // Before a run: the dead ports, whenever they were left, and no segment younger than a minute
  // (one a participant of a bench beside this one is making).
  EXPECT_EQ(remove_dead_dds_shm(3, dir.string()),
            (std::vector<std::string>{"fastrtps_port8161", "fastrtps_port8161_el", "fastrtps_port8165",
                                      "sem.fastrtps_port8161_mutex", "sem.fastrtps_port8167_mutex"}));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_orphan"));
  // An earlier crash's segment (of any domain: segments have no port) unchanged for over a
  // minute goes at start; one as old but held open stays, and so does a file not Fast DDS's.
  const auto two_minutes_ago = std::filesystem::file_time_type::clock::now() - std::chrono::minutes(2);
  touch("fastrtps_crashed");
  touch("fast_datasharing_crashed");
  touch("unrelated_old");
  // another user's (root can give it away: then it must stay, its owner may be out of our sight)
  touch("fastrtps_other_user");
  const bool given_away = ::chown((dir / "fastrtps_other_user").c_str(), 65534, 65534) == 0;
  for (const char* n :
       {"fastrtps_crashed", "fast_datasharing_crashed", "fastrtps_busy", "unrelated_old", "fastrtps_other_user"}) {
    std::filesystem::last_write_time(dir / n, two_minutes_ago);
  }
  if (!given_away) {
    std::filesystem::remove(dir / "fastrtps_other_user");  // not root: ours, it would go
  }
  EXPECT_EQ(remove_dead_dds_shm(3, dir.string()),
            (std::vector<std::string>{"fast_datasharing_crashed", "fastrtps_crashed"}));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_busy"));
  EXPECT_TRUE(std::filesystem::exists(dir / "unrelated_old"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_orphan"));
  if (given_away) {
    EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_other_user"));
  }
  std::filesystem::remove(dir / "fastrtps_other_user");
  touch("fastrtps_port8161");
  touch("fastrtps_port8161_el");
  touch("sem.fastrtps_port8161_mutex");
  auto removed = remove_orphan_dds_shm(before, 3, dir.string());
  EXPECT_EQ(removed, (std::vector<std::string>{"fast_datasharing_orphan", "fastrtps_orphan", "fastrtps_port8161",
                                               "fastrtps_port8161_el", "sem.fastrtps_port8161_mutex"}));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_port8169"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sem.fastrtps_port8169_mutex"));  // its port lives
  EXPECT_TRUE(std::filesystem::exists(dir / "sem.fastrtps_port8400_mutex"));
  // ports_only (after a clean run): the domain's port files go, nothing else.
  touch("fastrtps_orphan2");
  touch("sem.fastrtps_port8163_mutex");
  EXPECT_EQ(remove_orphan_dds_shm(before, 3, dir.string(), true),
            (std::vector<std::string>{"sem.fastrtps_port8163_mutex"}));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_orphan2"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sem.fastrtps_port8149_mutex"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_old"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_busy"));
  EXPECT_TRUE(std::filesystem::exists(dir / "unrelated_file"));
  std::filesystem::remove_all(dir);
}

TEST(LauncherTest, SharedMemoryPortNamesAreRecognisedExactly) {
  EXPECT_EQ(dds_shm_port("fastrtps_port7411"), 7411);
  EXPECT_EQ(dds_shm_port("fastrtps_port7411_el"), 7411);
  EXPECT_EQ(dds_shm_port("sem.fastrtps_port65535_mutex"), 65535);
  EXPECT_EQ(dds_shm_port("fastrtps_port"), std::nullopt);
  EXPECT_EQ(dds_shm_port("fastrtps_port74x1"), std::nullopt);
  EXPECT_EQ(dds_shm_port("fastrtps_port123456"), std::nullopt);
  EXPECT_EQ(dds_shm_port("fastrtps_0123456789abcdef"), std::nullopt);  // a segment
  EXPECT_EQ(dds_shm_port("sem.fastrtps_port7411_other"), std::nullopt);
}

TEST(InprocessTest, SameScenarioGivesTheSameEndStateBitForBit) {
  Scenario sc;
  sc.duration_ns = 30LL * 1'000'000'000LL;
  guidance::Config flight;
  flight.guidance.mode = guidance::GuidanceMode::kOpenLoop;
  flight.guidance.ignition_time_s = 5.0;
  const InprocessResult a = run_inprocess(sc, flight);
  const InprocessResult b = run_inprocess(sc, flight);
  EXPECT_EQ(a.steps, 6000u);
  ASSERT_TRUE(a.touchdown && b.touchdown);
  EXPECT_EQ(a.touchdown->reason, EndReason::kTimeLimit);
  EXPECT_EQ(a.final_truth.r_I_m, b.final_truth.r_I_m);
  EXPECT_EQ(a.final_truth.v_I_mps, b.final_truth.v_I_mps);
  EXPECT_EQ(a.final_truth.mass_kg, b.final_truth.mass_kg);
  EXPECT_LT(a.final_truth.mass_kg, sc.vehicle.dry_mass_kg + sc.vehicle.propellant_kg);  // it burned
}

}  // namespace
}  // namespace lunar::bench

namespace lunar::bench {
namespace {

/// A scenario flown in process and judged as lunar-bench judges it (the verdict starts as landed
/// and judge_run corrects it).
struct JudgedRun {
  InprocessResult r;
  RunSummary s;
};

JudgedRun fly_and_judge(const Scenario& sc, const guidance::Config& flight, std::ostream* trace = nullptr) {
  JudgedRun j{run_inprocess(sc, flight, nullptr, nullptr, 1000, trace), RunSummary{}};
  j.s.sim_time_s = j.r.sim_time_s;
  j.s.touchdown = j.r.touchdown;
  j.s.guidance_aborted = j.r.guidance_aborted;
  j.s.verdict = Verdict::kLanded;
  judge_run(j.s, sc);
  return j;
}

JudgedRun fly_and_judge(const Scenario& sc, std::ostream* trace = nullptr) {
  return fly_and_judge(sc, load_flight_for(sc), trace);
}

Scenario deploy_scenario(const std::string& name) {
  return load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
}

/// The scenario with one more operator command on its timeline.
Scenario with_command(Scenario sc, double t_s, const char* command, double lat_deg = 0.0, double lon_deg = 0.0) {
  CommandConfig c;
  c.t_s = t_s;
  c.command = *parse_command(command);
  c.lat_deg = lat_deg;
  c.lon_deg = lon_deg;
  sc.commands.push_back(c);
  return sc;
}

/// Landed on contact with every limit met, and `limits` of them stated.
void expect_landed_within_limits(const JudgedRun& j, std::size_t limits) {
  ASSERT_TRUE(j.r.touchdown.has_value());
  EXPECT_EQ(j.r.touchdown->reason, EndReason::kContact);
  EXPECT_EQ(j.s.verdict, Verdict::kLanded);
  ASSERT_EQ(j.s.limits.size(), limits);
  for (const auto& l : j.s.limits) {
    EXPECT_TRUE(l.pass) << l.name << " = " << l.value << " > " << l.limit;
  }
}

// GIVEN each closed-loop scenario of deploy/scenarios with ideal sensors WHEN it runs in process
// (the same cores and schedule as the multi-process bench) THEN it lands and meets every limit it
// states: the numbers (vertical <= 1.0 m/s, horizontal <= 0.2 m/s, tilt <= 3 deg; miss
// <= 10 m nominal and from the 100 x 15 km descent orbit, <= 50 m cross range and retarget).
class ClosedLoopScenarioTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ClosedLoopScenarioTest, LandsWithinItsLimits) {
  const Scenario sc = deploy_scenario(GetParam());
  ASSERT_FALSE(sc.limits.miss_distance_m == std::nullopt);
  const JudgedRun j = fly_and_judge(sc);
  expect_landed_within_limits(j, 4);
  EXPECT_EQ(exit_code(j.s, sc.expect_verdict), kExitOk);
}

INSTANTIATE_TEST_SUITE_P(DeployScenarios, ClosedLoopScenarioTest,
                         ::testing::Values("nominal", "crossrange-5deg", "retarget", "descent-orbit-100x15"));

// GIVEN nominal-stim300 (STIM300-class IMU, altimeter and velocimeter with their errors, a
// dispersed handover) WHEN it runs in process THEN it lands within the limits (vertical
// <= 2.0 m/s, horizontal <= 0.5 m/s, tilt <= 12 deg); the miss is reported, not limited (the
// horizontal position is not observable with these sensors), and the terminal phase, knowing it,
// nulls the velocity instead of chasing the estimate: no hover, propellant left.
TEST(ClosedLoopScenarioTest, Stim300LandsSoftlyWithTheMissReported) {
  const Scenario sc = deploy_scenario("nominal-stim300");
  EXPECT_FALSE(sc.limits.miss_distance_m.has_value());
  const JudgedRun j = fly_and_judge(sc);
  expect_landed_within_limits(j, 3);
  ASSERT_TRUE(j.r.touchdown.has_value());
  EXPECT_GT(j.r.touchdown->miss_distance_m, 10.0);  // navigation errors, not a perfect landing by accident
  EXPECT_LT(j.r.touchdown->miss_distance_m, 5000.0);
  EXPECT_GT(j.r.touchdown->propellant_left_kg, 50.0);
  EXPECT_EQ(exit_code(j.s, sc.expect_verdict), kExitOk);
}

/// One row of the guidance trace (once a sim second and at each phase change).
struct TraceRow {
  double t_s = 0.0;
  std::string phase;
  double altitude_m = 0.0;  ///< truth
  double speed_mps = 0.0;   ///< truth, relative to the surface
  std::string message;
};

std::vector<TraceRow> parse_trace(const std::string& csv) {
  std::vector<TraceRow> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    TraceRow r;
    std::istringstream f(line);
    std::string cell;
    std::getline(f, cell, ',');
    r.t_s = std::stod(cell);
    std::getline(f, r.phase, ',');
    std::getline(f, cell, ',');
    r.altitude_m = std::stod(cell);
    std::getline(f, cell, ',');
    r.speed_mps = std::stod(cell);
    const auto q = line.find('"');  // the message, last and quoted (it may hold commas)
    r.message = q == std::string::npos ? "" : line.substr(q + 1, line.size() - q - 2);
    rows.push_back(r);
  }
  return rows;
}

// GIVEN descent-orbit-perilune (the site 10 deg past the 15 km perilune of a 100 x 15 km orbit:
// no gravity turn reaches it) WHEN it runs in process THEN it lands within the nominal limits
// (miss <= 10 m); on the way the pitched braking phase holds the altitude of its ignition to
// within 100 m for more than 100 s while it takes off more than 40 % of the speed, then hands
// over to the gravity turn's predictor-corrector, and every status message of the trace fits the
// IDL's string<64>.
TEST(ClosedLoopScenarioTest, PastALowPeriluneItBrakesPitchedThenFliesTheGravityTurn) {
  const Scenario sc = deploy_scenario("descent-orbit-perilune");
  std::ostringstream trace;
  const JudgedRun j = fly_and_judge(sc, &trace);
  expect_landed_within_limits(j, 4);
  EXPECT_EQ(exit_code(j.s, sc.expect_verdict), kExitOk);
  const std::vector<TraceRow> rows = parse_trace(trace.str());
  std::vector<TraceRow> pitched;
  bool handed_over = false;
  for (const TraceRow& r : rows) {
    EXPECT_LE(r.message.size(), 64u) << r.message;
    if (r.message.starts_with("braking: pitched")) {
      pitched.push_back(r);
    }
    handed_over = handed_over || (!pitched.empty() && r.message == "braking: predictor-corrector");
  }
  ASSERT_GT(pitched.size(), 100u);
  EXPECT_TRUE(handed_over);
  for (const TraceRow& r : pitched) {
    EXPECT_NEAR(r.altitude_m, pitched.front().altitude_m, 100.0) << "t = " << r.t_s;
  }
  EXPECT_LT(pitched.back().speed_mps, 0.6 * pitched.front().speed_mps);
  EXPECT_LT(pitched.front().altitude_m, 20e3);  // near the perilune, where the gravity turn cannot reach
}

// GIVEN descent-orbit-perilune with a retarget during the pitched leg (5.4 km further downrange,
// 1.5 km north) WHEN it runs THEN the retarget is accepted (the leg's throttle closes the new
// range) and it lands within the nominal limits on the new site; a retarget 450 km further is
// out of reach: rejected (the status says so for 2 s), the landing on the old site.
TEST(ClosedLoopScenarioTest, ARetargetDuringThePitchedLegIsFlownWhenWithinReach) {
  for (const double lon_deg : {10.3, 25.0}) {
    // 86 s into the leg.
    const Scenario sc = with_command(deploy_scenario("descent-orbit-perilune"), 1150.0, "retarget",
                                     lon_deg < 20.0 ? 0.05 : 0.0, lon_deg);
    std::ostringstream trace;
    const JudgedRun j = fly_and_judge(sc, &trace);
    ASSERT_TRUE(j.r.touchdown.has_value());
    EXPECT_EQ(j.r.touchdown->reason, EndReason::kContact);
    const std::vector<TraceRow> rows = parse_trace(trace.str());
    const bool rejected = std::any_of(rows.begin(), rows.end(),
                                      [](const TraceRow& r) { return r.message == "retarget rejected: out of reach"; });
    if (lon_deg < 20.0) {
      EXPECT_FALSE(rejected);
      expect_landed_within_limits(j, 4);  // the miss from the new site
    } else {
      EXPECT_TRUE(rejected);
      // Landed softly on the old site: the miss is measured from the commanded one, 15 deg of
      // the equator (454.85 km) away.
      EXPECT_NEAR(j.r.touchdown->miss_distance_m, 454.85e3, 100.0);
      EXPECT_LT(j.r.touchdown->vertical_speed_mps, 1.0);
    }
  }
}

// GIVEN descent-orbit-perilune with an abort during the pitched leg WHEN it runs THEN the verdict
// is aborted and the lander holds the altitude of the abort (15 km) with its velocity nulled.
TEST(ClosedLoopScenarioTest, AnAbortDuringThePitchedLegHoldsItsAltitude) {
  Scenario sc = with_command(deploy_scenario("descent-orbit-perilune"), 1150.0, "abort");
  sc.duration_ns = s_to_ns(1500.0);
  const JudgedRun j = fly_and_judge(sc);
  EXPECT_EQ(j.s.verdict, Verdict::kAborted);
  EXPECT_NEAR(j.r.final_truth.altitude_m, 15e3, 200.0);
  EXPECT_LT(j.r.final_truth.v_rel_I_mps.norm(), 1.0);
}

// GIVEN descent-orbit-perilune with pitched_braking off WHEN it runs THEN targeting finds no
// thrust/mass for a gravity turn, never ignites, and the lander stays in orbit with all its
// propellant: no touchdown.
TEST(ClosedLoopScenarioTest, WithoutPitchedBrakingThatSiteIsUnreachable) {
  Scenario sc = deploy_scenario("descent-orbit-perilune");
  guidance::Config flight = load_flight_for(sc);
  flight.guidance.pitched_braking = false;
  sc.duration_ns = s_to_ns(1200.0);  // the pitched ignition comes at 1065 s
  std::ostringstream trace;
  const JudgedRun j = fly_and_judge(sc, flight, &trace);
  EXPECT_EQ(j.s.verdict, Verdict::kNoTouchdown);
  EXPECT_GT(j.r.final_truth.altitude_m, 14e3);
  EXPECT_DOUBLE_EQ(j.r.final_truth.mass_kg, sc.vehicle.dry_mass_kg + sc.vehicle.propellant_kg);
  const std::vector<TraceRow> rows = parse_trace(trace.str());
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back().phase, "ignition_wait");
  EXPECT_EQ(rows.back().message, "unreachable: no thrust/mass meets the gate");
}

// GIVEN the nominal scenario with the abort command on its timeline during braking WHEN it runs
// THEN the verdict is aborted (not landed), the run does not touch down at speed.
TEST(ClosedLoopScenarioTest, AbortDuringBrakingIsReportedAsAborted) {
  Scenario sc = with_command(deploy_scenario("nominal"), 700.0, "abort");
  sc.duration_ns = s_to_ns(900.0);
  const JudgedRun j = fly_and_judge(sc);
  EXPECT_TRUE(j.r.guidance_aborted);  // the flight computer flew its abort: that is the verdict's source
  EXPECT_EQ(j.s.verdict, Verdict::kAborted);
  // It climbs to and holds the safe altitude instead of landing: still high at the end.
  EXPECT_GT(j.r.final_truth.altitude_m, 1000.0);
}

// GIVEN runs whose scenario timeline holds an abort WHEN judged THEN the verdict follows what
// happened, not the file: a crash stays crashed, a run the computer never aborted (its abort was
// refused, or never reached) without contact is no_touchdown, and only a flown abort is aborted.
TEST(SummaryTest, TheAbortVerdictComesFromTheFlightNotFromTheTimeline) {
  Scenario sc;
  CommandConfig abort;
  abort.t_s = 10.0;
  abort.command = OperatorCommandType::kAbort;
  sc.commands.push_back(abort);
  Touchdown crash;
  crash.reason = EndReason::kContact;
  crash.vertical_speed_mps = 12.0;  // outside the 3 m/s envelope
  RunSummary crashed;
  crashed.sim_time_s = 100.0;
  crashed.touchdown = crash;
  crashed.verdict = Verdict::kLanded;
  judge_run(crashed, sc);
  EXPECT_EQ(crashed.verdict, Verdict::kCrashed);
  crashed.verdict = Verdict::kLanded;
  crashed.guidance_aborted = true;  // aborted, and crashed anyway: a crash
  judge_run(crashed, sc);
  EXPECT_EQ(crashed.verdict, Verdict::kCrashed);
  Touchdown time_limit;
  time_limit.reason = EndReason::kTimeLimit;
  RunSummary up;
  up.sim_time_s = 100.0;
  up.touchdown = time_limit;
  up.verdict = Verdict::kLanded;
  judge_run(up, sc);
  EXPECT_EQ(up.verdict, Verdict::kNoTouchdown);  // the abort on the timeline was never flown
  up.verdict = Verdict::kLanded;
  up.guidance_aborted = true;
  judge_run(up, sc);
  EXPECT_EQ(up.verdict, Verdict::kAborted);
  EXPECT_EQ(to_json(up)["guidance_aborted"], true);
}

}  // namespace
}  // namespace lunar::bench

namespace lunar::bench {
namespace {

/// Records the guidance's thrust-scale estimate at the end of braking.
struct ThrustScaleHook : GuidanceHook {
  double braking_scale = 0.0;
  void after_step(const guidance::Outputs& out) override {
    if (out.status.phase == guidance::Phase::kBraking) {
      braking_scale = out.status.thrust_scale;
    }
  }
};

// GIVEN the truth differing from the flight configuration (thrust -3 %, Isp -1 %, dry mass +2 %,
// the IMU twice as bad as its datasheet, an altimeter bias the filter does not know, and all at
// once) WHEN flown in process THEN each lands inside nominal-stim300's limits (2.0 / 0.5 m/s,
// 12 deg) with propellant left, and with thrust -3 % the engine-performance estimate from the
// accelerometers has found the 3 %.
class MismatchScenarioTest : public ::testing::TestWithParam<const char*> {};

TEST_P(MismatchScenarioTest, LandsWithinTheStim300Limits) {
  const Scenario sc = deploy_scenario(GetParam());
  ASSERT_EQ(sc.flight_file, deploy_scenario("nominal-stim300").flight_file);  // the same flight computer
  ThrustScaleHook hook;
  JudgedRun j{run_inprocess(sc, load_flight_for(sc), nullptr, nullptr, 1000, nullptr, nullptr, &hook), RunSummary{}};
  j.s.sim_time_s = j.r.sim_time_s;
  j.s.touchdown = j.r.touchdown;
  j.s.guidance_aborted = j.r.guidance_aborted;
  j.s.verdict = Verdict::kLanded;
  judge_run(j.s, sc);
  expect_landed_within_limits(j, 3);
  ASSERT_TRUE(j.r.touchdown.has_value());
  EXPECT_GT(j.r.touchdown->propellant_left_kg, 50.0);
  if (std::string(GetParam()) == "mismatch-thrust") {
    EXPECT_NEAR(hook.braking_scale, 6305.0 / 6500.0, 0.003);
  } else if (std::string(GetParam()) == "mismatch-dry-mass") {
    EXPECT_NEAR(hook.braking_scale, 1600.0 / 1614.0, 0.003);  // m_model / m_true, held by the mass model
  }
}

INSTANTIATE_TEST_SUITE_P(DeployScenarios, MismatchScenarioTest,
                         ::testing::Values("mismatch-thrust", "mismatch-isp", "mismatch-dry-mass", "mismatch-imu-2x",
                                           "mismatch-altimeter-bias", "mismatch-all"));

}  // namespace
}  // namespace lunar::bench
