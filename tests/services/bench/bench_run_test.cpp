// BenchRunTest: the supervised run of lunar-bench (discovery, START, supervision, STOP,
// judging) against a fake launcher, a scripted fake transport and a fake clock: no DDS, no
// processes, no sleeping.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "../../support/config_error.hpp"
#include "lunar/bench/clock.hpp"
#include "lunar/bench/flight.hpp"
#include "lunar/bench/hosts.hpp"
#include "lunar/bench/launcher.hpp"
#include "lunar/bench/run.hpp"
#include "lunar/bench/transport.hpp"
#include "lunar/common/errors.hpp"

namespace lunar::bench {
namespace {

namespace fs = std::filesystem;

/// Services as they come through the transport, scripted on the fake clock: at(t, fn) runs fn
/// once the clock has reached t (checked on every call the bench makes). Records every send.
class FakeTransport final : public BenchTransport {
 public:
  explicit FakeTransport(FakeClock& clock) : clock_(clock) {}

  /// Runs fn once the clock reaches t_s (events at the same time run in the order given).
  void at(double t_s, std::function<void()> fn) {
    script_.push_back({t_s, std::move(fn)});
    std::stable_sort(script_.begin(), script_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  /// What the services publish.
  void heartbeat(const std::string& process, ServiceState state, const std::string& info = "", std::uint64_t steps = 0,
                 std::int64_t sim_time_ns = 0) {
    heartbeats_.push_back({process, state, info, steps, 0, sim_time_ns});
  }
  /// The plant's end report: the touchdown, and its last instant (the bus step it ended on).
  void end_report(const Touchdown& t, std::int64_t last_ns) { end_report_ = EndReport{t, last_ns}; }
  void truth(const TruthProgress& t) { truth_ = t; }
  void phase(const std::string& p) { phase_ = p; }
  void request_shutdown() { shutdown_ = true; }

  /// Called with every control message the bench sends (a service's reaction).
  std::function<void(const ControlMessage&)> on_control;
  /// Every control message sent, with the clock time it was sent at.
  std::vector<std::pair<double, ControlMessage>> sent;

  /// Every handover state sent, with the clock time and its run id.
  std::vector<std::pair<double, guidance::Handover>> handovers;
  std::vector<std::uint64_t> handover_run_ids;
  /// How many sends it takes before the order of sends: handover first, then controls.
  std::size_t controls_before_handover = 0;

  bool send_handover(const guidance::Handover& h, std::uint64_t run_id) override {
    run_due();
    handovers.emplace_back(clock_.now_s(), h);
    handover_run_ids.push_back(run_id);
    controls_before_handover = sent.size();
    return true;
  }

  bool send_control(const ControlMessage& m) override {
    run_due();
    EXPECT_FALSE(closed_at) << "a control message sent after close()";
    sent.emplace_back(clock_.now_s(), m);
    if (on_control) {
      on_control(m);
    }
    return true;
  }
  void poll_heartbeats(std::vector<ServiceHeartbeat>& out) override {
    run_due();
    out.insert(out.end(), heartbeats_.begin(), heartbeats_.end());
    heartbeats_.clear();
  }
  std::optional<EndReport> poll_end_report() override { return take(end_report_); }
  std::optional<TruthProgress> poll_truth() override { return take(truth_); }
  std::optional<std::string> poll_phase() override { return take(phase_); }
  void wait_for(double seconds, WakeOn wake) override {
    run_due();
    if ((wake == WakeOn::kHeartbeat ? !heartbeats_.empty() : end_report_.has_value()) || shutdown_) {
      return;
    }
    const double until = clock_.now_s() + seconds;
    const double next = script_.empty() ? until : std::min(until, std::max(script_.front().first, clock_.now_s()));
    clock_.advance(next - clock_.now_s());
    run_due();
  }
  bool shutdown_requested() const override { return shutdown_; }
  int control_readers() const override { return control_readers_matched; }
  int handover_readers() const override { return handover_readers_matched; }
  void close() override {
    run_due();
    closed_at = clock_.now_s();
  }

  /// What the bench's writers have matched (every service's reader, by default).
  int control_readers_matched = 4;
  int handover_readers_matched = 2;
  /// When the bench left the bus.
  std::optional<double> closed_at;

 private:
  void run_due() {
    while (!script_.empty() && script_.front().first <= clock_.now_s()) {
      auto fn = std::move(script_.front().second);
      script_.erase(script_.begin());
      fn();
    }
  }
  template <class T>
  std::optional<T> take(std::optional<T>& v) {
    run_due();
    return std::exchange(v, std::nullopt);
  }

  FakeClock& clock_;
  std::vector<std::pair<double, std::function<void()>>> script_;
  std::vector<ServiceHeartbeat> heartbeats_;
  std::optional<EndReport> end_report_;
  std::optional<TruthProgress> truth_;
  std::optional<std::string> phase_;
  bool shutdown_ = false;
};

const std::vector<std::string> kServices = {"monitor", "plant", "imu", "guidance"};
// FakeLauncher numbers its processes from 1000, in spawn order.
constexpr pid_t kMonitor = 1000, kPlant = 1001, kImu = 1002, kGuidance = 1003;

/// One bench run on fakes, in its own output directory, on the integration tests' short scenario.
struct FakeBench {
  explicit FakeBench(const std::string& name)
      : dir(fs::temp_directory_path() / ("lunar_bench_run_test_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(dir);
    fs::create_directories(dir / "shm");
    opts.scenario_file = std::string(LUNAR_SOURCE_DIR) + "/tests/integration/scenarios/short.yaml";
    opts.out_dir = (dir / "out").string();
    opts.bin_dir = "/opt/lunar/bin";
    opts.progress = false;
    sc = load_scenario(opts.scenario_file);
    setup.domain_id = 7;
    setup.profiles_file = "/etc/lunar/profiles.xml";
    setup.run_id = 42;
    setup.shm_dir = (dir / "shm").string();
  }
  ~FakeBench() { fs::remove_all(dir); }

  int run() {
    s = begin_summary(opts, sc);
    setup.shm_before = list_dds_shm(setup.shm_dir);  // as the adapter lists it
    return run_supervised(opts, sc, setup, launcher, transport, clock, s);
  }

  /// Every service reports `state` at t_s.
  void all_report(double t_s, ServiceState state) {
    transport.at(t_s, [this, state] {
      for (const auto& n : kServices) {
        transport.heartbeat(n, state);
      }
    });
  }
  /// From 0.6 s, every 250 ms for n beats, each service not `silent(name, t)` reports running at
  /// sim time t (its heartbeat schedule).
  template <class Silent>
  void heartbeat_every_250ms(int n, Silent silent) {
    for (int k = 0; k < n; ++k) {
      const double t = 0.6 + 0.25 * k;
      transport.at(t, [this, t, silent] {
        for (const auto& name : kServices) {
          if (!silent(name, t)) {
            transport.heartbeat(name, ServiceState::kRunning, "", 0, static_cast<std::int64_t>(t * 1e9));
          }
        }
      });
    }
  }
  /// On STOP, every service still running (a restarted one too) exits with 0 after 0.3 s, the
  /// plant's final heartbeat first (steps, sim time of the end).
  void services_exit_on_stop(std::uint64_t steps = 4000, std::int64_t sim_time_ns = 20'000'000'000LL) {
    transport.on_control = [this, steps, sim_time_ns](const ControlMessage& m) {
      if (m.command != ControlCommand::kStop) {
        return;
      }
      transport.at(clock.now_s() + 0.3, [this, steps, sim_time_ns] {
        transport.heartbeat("plant", ServiceState::kStopping, "", steps, sim_time_ns);
        for (pid_t p = kMonitor; p < kMonitor + static_cast<pid_t>(launcher.spawned.size()); ++p) {
          if (!launcher.poll(p)) {
            launcher.exit(p, 0);
          }
        }
      });
    };
  }
  /// A soft landing on the site, inside every limit of the scenario, reported at t_s.
  void lands_at(double t_s) {
    transport.at(t_s, [this] {
      transport.truth({19'000'000'000LL, 0.0, 0.6});
      transport.phase("touchdown");
      Touchdown td;
      td.vertical_speed_mps = 0.6;
      td.horizontal_speed_mps = 0.05;
      td.tilt_deg = 0.5;
      td.miss_distance_m = 2.0;
      td.time_s = 19.0;  // contact within the bus step that ends at 19.005 s
      transport.end_report(td, 19'005'000'000LL);
    });
  }
  std::vector<ControlCommand> sent_commands() const {
    std::vector<ControlCommand> c;
    for (const auto& [t, m] : transport.sent) {
      c.push_back(m.command);
    }
    return c;
  }
  std::string log_of(const std::string& n) const { return (fs::path(opts.out_dir) / "logs" / (n + ".log")).string(); }
  nlohmann::json summary_json() const {
    std::ifstream in(fs::path(opts.out_dir) / "summary.json");
    return nlohmann::json::parse(in);
  }
  std::vector<std::optional<int>> exit_codes() const {
    std::vector<std::optional<int>> c;
    for (const auto& p : s.processes) {
      c.push_back(p.exit_code);
    }
    return c;
  }

  fs::path dir;
  FakeClock clock;
  FakeLauncher launcher;
  FakeTransport transport{clock};
  RunOptions opts;
  Scenario sc;
  BenchSetup setup;
  RunSummary s;
};

void touch(const fs::path& p) {
  std::ofstream(p) << "x";
}

TEST(BenchRunTest, NominalRunSendsTimelineThenStartThenStopAndLands) {
  // GIVEN a scenario with a timeline, services that get ready at 1 s, land at 1.5 s, and exit on STOP
  FakeBench b("nominal");
  b.sc.commands = {{0.5, OperatorCommandType::kArm, 0.0, 0.0}, {2.0, OperatorCommandType::kRetarget, 0.01, 20.02}};
  b.all_report(1.0, ServiceState::kReady);
  b.lands_at(1.5);
  b.services_exit_on_stop(4000, 20'000'000'000LL);
  touch(b.dir / "shm" / "fastrtps_before");
  b.transport.at(1.2, [&] {
    touch(b.dir / "shm" / "fastrtps_of_a_live_run");
    touch(b.dir / "shm" / "sem.fastrtps_port9163_mutex");  // of domain 7 (ports 9150..9399)
    touch(b.dir / "shm" / "sem.fastrtps_port7413_mutex");  // of domain 0
  });

  // WHEN the bench runs
  const int rc = b.run();

  // THEN every service was started with the run's domain, profiles, output and run id, the flight
  // computer with its flight configuration instead of the scenario
  ASSERT_EQ(b.launcher.spawned.size(), 4u);
  for (std::size_t i = 0; i < kServices.size(); ++i) {
    const bool flight = kServices[i] == "guidance";
    std::vector<std::string> want = {"/opt/lunar/bin/lunar-" + kServices[i],
                                     flight ? "--flight" : "--scenario",
                                     flight ? b.sc.flight_file : b.opts.scenario_file,
                                     "--domain",
                                     "7",
                                     "--profiles",
                                     "/etc/lunar/profiles.xml",
                                     "--out",
                                     b.opts.out_dir,
                                     "--run-id",
                                     "42"};
    if (kServices[i] == "monitor") {  // and the live stream's port, the bench's default
      want.insert(want.end(), {"--live-port", "8765"});
    }
    EXPECT_EQ(b.launcher.spawned[i], want);
  }
  // the handover state first, the scenario's, with the run id
  ASSERT_EQ(b.transport.handovers.size(), 1u);
  EXPECT_EQ(b.transport.controls_before_handover, 0u);
  EXPECT_DOUBLE_EQ(b.transport.handovers[0].first, 1.0);
  EXPECT_EQ(b.transport.handovers[0].second.r_I_m, make_handover(b.sc).r_I_m);
  EXPECT_EQ(b.transport.handover_run_ids[0], 42u);
  // the timeline, time-tagged, then START once all were ready, then STOP after the touchdown
  EXPECT_EQ(b.sent_commands(), (std::vector<ControlCommand>{ControlCommand::kArm, ControlCommand::kRetarget,
                                                            ControlCommand::kStart, ControlCommand::kStop}));
  const auto& sent = b.transport.sent;
  EXPECT_EQ(sent[0].second.sim_time_ns, 500'000'000LL);
  EXPECT_EQ(sent[1].second.sim_time_ns, 2'000'000'000LL);
  EXPECT_DOUBLE_EQ(sent[1].second.lat_deg, 0.01);
  EXPECT_DOUBLE_EQ(sent[1].second.lon_deg, 20.02);
  EXPECT_EQ(sent[2].second.sim_time_ns, 0);
  for (const auto& [t, m] : sent) {
    EXPECT_EQ(m.run_id, 42u);
  }
  EXPECT_DOUBLE_EQ(sent[2].first, 1.0);
  EXPECT_DOUBLE_EQ(sent[3].first, 1.5);
  // STOP names the plant's last instant: the services process every input up to it and leave
  EXPECT_EQ(sent[3].second.sim_time_ns, 19'005'000'000LL);
  // the verdict, the plant's final heartbeat as authority on steps and sim time, every exit code
  EXPECT_EQ(rc, kExitOk);
  EXPECT_EQ(b.s.verdict, Verdict::kLanded);
  EXPECT_EQ(b.s.message, "");
  EXPECT_EQ(b.s.steps, 4000u);
  EXPECT_DOUBLE_EQ(b.s.sim_time_s, 20.0);
  EXPECT_NEAR(b.s.run_wall_time_s, 0.5, 1e-9);
  EXPECT_NEAR(b.s.wall_time_s, 1.8, 0.03);  // STOP at 1.5, the services gone 0.3 s later
  EXPECT_EQ(b.s.mode, "lockstep");
  EXPECT_EQ(b.s.domain_id, 7);
  ASSERT_TRUE(b.s.touchdown);
  EXPECT_DOUBLE_EQ(b.s.touchdown->miss_distance_m, 2.0);
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 0, 0}));
  EXPECT_TRUE(b.launcher.terminated.empty());  // they exited on STOP
  const auto j = b.summary_json();
  EXPECT_EQ(j["verdict"], "landed");
  EXPECT_EQ(j["processes"][2]["name"], "imu");
  EXPECT_EQ(j["processes"][2]["pid"], kImu);
  // the bench left the bus once the services were gone; nothing was killed, so of the shared
  // memory only the unused port files of the run's own domain were swept
  ASSERT_TRUE(b.transport.closed_at);
  EXPECT_NEAR(*b.transport.closed_at, 1.8, 0.03);
  EXPECT_TRUE(fs::exists(b.dir / "shm" / "fastrtps_before"));
  EXPECT_TRUE(fs::exists(b.dir / "shm" / "fastrtps_of_a_live_run"));
  EXPECT_FALSE(fs::exists(b.dir / "shm" / "sem.fastrtps_port9163_mutex"));
  EXPECT_TRUE(fs::exists(b.dir / "shm" / "sem.fastrtps_port7413_mutex"));
}

TEST(BenchRunTest, StartWaitsUntilTheBenchsOwnWritersMatchedEveryReader) {
  // GIVEN services READY at 0.5 s (their readers matched the bench's writers), while the bench's
  // control writer has matched the plant's reader only at 2 s, and its handover writer the
  // flight computer's only at 2.5 s (discovery one-sided for a while)
  FakeBench b("writers");
  b.transport.control_readers_matched = 3;
  b.transport.handover_readers_matched = 1;
  b.all_report(0.5, ServiceState::kReady);
  b.transport.at(2.0, [&] { b.transport.control_readers_matched = 4; });
  b.transport.at(2.5, [&] { b.transport.handover_readers_matched = 2; });
  b.lands_at(3.0);
  b.services_exit_on_stop();

  const int rc = b.run();

  // THEN the handover and START went out once both writers had matched, and the run landed
  EXPECT_EQ(rc, kExitOk);
  ASSERT_EQ(b.transport.handovers.size(), 1u);
  EXPECT_NEAR(b.transport.handovers[0].first, 2.5, 0.06);
  ASSERT_EQ(b.sent_commands(), (std::vector<ControlCommand>{ControlCommand::kStart, ControlCommand::kStop}));
  EXPECT_NEAR(b.transport.sent[0].first, 2.5, 0.06);
}

TEST(BenchRunTest, AWriterThatNeverMatchesEndsDiscoveryNamingTheCounts) {
  // GIVEN every service READY, but the bench's control writer matched by 3 of the 4 services and
  // its handover writer by 1 of its 2 readers, for good
  FakeBench b("unmatched");
  b.opts.discovery_timeout_s = 4.0;
  b.transport.control_readers_matched = 3;
  b.transport.handover_readers_matched = 1;
  b.all_report(0.5, ServiceState::kReady);

  const int rc = b.run();

  // THEN discovery times out with both counts named, and nothing was sent
  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.message,
            "discovery timed out after 4 s: bench control matched 3 of 4 services; handover state matched 1 of 2 "
            "readers (monitor, flight computer)");
  EXPECT_TRUE(b.transport.sent.empty());
  EXPECT_TRUE(b.transport.handovers.empty());
}

TEST(BenchRunTest, DiscoveryTimeoutNamesWhatIsNotReadyAndWhy) {
  // GIVEN an imu that never sends a heartbeat and a guidance still waiting for a peer
  FakeBench b("discovery");
  b.opts.discovery_timeout_s = 4.0;
  b.transport.at(0.5, [&] {
    b.transport.heartbeat("monitor", ServiceState::kReady);
    b.transport.heartbeat("plant", ServiceState::kReady);
    b.transport.heartbeat("guidance", ServiceState::kStarting, "waiting for ImuSample writer");
  });

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.verdict, Verdict::kFailed);
  EXPECT_EQ(b.s.message, "discovery timed out after 4 s: imu: no heartbeat; guidance: waiting for ImuSample writer");
  EXPECT_TRUE(b.transport.sent.empty());  // no START
  EXPECT_GT(b.clock.now_s(), 4.0);
  EXPECT_LT(b.clock.now_s(), 4.1);
  EXPECT_EQ(b.launcher.terminated, (std::vector<pid_t>{kMonitor, kPlant, kImu, kGuidance}));
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 0, 0}));
  EXPECT_EQ(b.summary_json()["message"], b.s.message);
}

TEST(BenchRunTest, AServiceThatDiesIsNamedWithItsExitCodeAndLogAndItsSharedMemoryRemoved) {
  // GIVEN a run in which lunar-imu (restart policy fail) is killed (SIGKILL) at 3 s, leaving
  // shared memory behind, and services that ignore STOP until SIGTERM
  FakeBench b("dies");
  b.sc.restart.imu = false;
  b.all_report(0.5, ServiceState::kReady);
  touch(b.dir / "shm" / "fastrtps_before");
  b.transport.at(3.0, [&] {
    touch(b.dir / "shm" / "fastrtps_port_of_imu");
    b.launcher.exit(kImu, 137);
  });

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.verdict, Verdict::kFailed);
  EXPECT_EQ(b.s.message, "lunar-imu (pid 1002) died with exit code 137 (signal 9); see " + b.log_of("imu"));
  ASSERT_EQ(b.s.deaths.size(), 1u);
  EXPECT_EQ(b.s.deaths[0].action, "failed");
  EXPECT_FALSE(b.s.deaths[0].detected_after_s);  // not the bench's own kill
  EXPECT_EQ(b.sent_commands(), (std::vector<ControlCommand>{ControlCommand::kStart, ControlCommand::kStop}));
  EXPECT_NEAR(b.transport.sent[1].first, 3.0, 1e-9);
  // STOP, 20 s for the others to exit on their own, then SIGTERM by PID: the dead one is left alone
  EXPECT_GE(b.clock.now_s(), 3.0 + kStopWaitS);
  EXPECT_LT(b.clock.now_s(), 3.0 + kStopWaitS + 0.1);
  EXPECT_EQ(b.launcher.terminated, (std::vector<pid_t>{kMonitor, kPlant, kGuidance}));
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 137, 0}));
  EXPECT_FALSE(fs::exists(b.dir / "shm" / "fastrtps_port_of_imu"));
  EXPECT_TRUE(fs::exists(b.dir / "shm" / "fastrtps_before"));
}

// GIVEN a scenario whose monitor is killed at 3 s of sim time (a kill_service fault) and the
// default restart policy WHEN the truth reaches 3 s THEN the bench sends SIGKILL to the monitor,
// sees it dead on its next look, starts a new one recording segment 1, and the run goes on to
// its landing; the summary has the death, both segments and the second one's digest.
TEST(BenchRunTest, AKilledMonitorIsRestartedIntoANewRecordingSegmentAndTheRunGoesOn) {
  FakeBench b("restart");
  FaultConfig kill;
  kill.type = "kill_service";
  kill.service = "monitor";
  kill.t_s = 3.0;
  b.sc.faults.push_back(kill);
  b.all_report(0.5, ServiceState::kReady);
  b.all_report(0.6, ServiceState::kRunning);
  b.transport.at(2.0, [&] { b.transport.truth({2'000'000'000LL, 5000.0, 100.0}); });
  b.transport.at(3.2, [&] { b.transport.truth({3'100'000'000LL, 4000.0, 90.0}); });
  b.transport.at(4.0, [&] {
    std::ofstream(fs::path(b.opts.out_dir) / "digest-1.json")
        << R"({"digest": "abc", "samples": 120, "gaps": 0, "before_first": 40})";
  });
  b.lands_at(6.0);
  b.services_exit_on_stop();
  // an earlier run's digest in OUT: never this run's first segment (its monitor writes none)
  fs::create_directories(b.opts.out_dir);
  std::ofstream(fs::path(b.opts.out_dir) / "digest.json") << R"({"digest": "old", "samples": 9, "gaps": 5})";

  const int rc = b.run();

  EXPECT_EQ(rc, kExitOk) << b.s.message;
  EXPECT_EQ(b.s.verdict, Verdict::kLanded);
  EXPECT_EQ(b.s.gaps, 0u);
  EXPECT_EQ(b.launcher.killed.front(), kMonitor);
  ASSERT_EQ(b.launcher.spawned.size(), 5u);
  const std::vector<std::string>& again = b.launcher.spawned[4];
  EXPECT_EQ(again[0], "/opt/lunar/bin/lunar-monitor");
  const auto seg = std::find(again.begin(), again.end(), "--segment");
  ASSERT_NE(seg, again.end());
  EXPECT_EQ(*(seg + 1), "1");
  ASSERT_EQ(b.s.deaths.size(), 1u);
  const ServiceDeath& d = b.s.deaths[0];
  EXPECT_EQ(d.service, "monitor");
  EXPECT_EQ(d.pid, kMonitor);
  EXPECT_EQ(d.exit_code, 137);
  EXPECT_EQ(d.action, "restarted");
  EXPECT_EQ(d.new_pid, 1004);
  EXPECT_EQ(d.segment, 1);
  EXPECT_NEAR(d.sim_time_s, 3.1, 1e-9);
  ASSERT_TRUE(d.detected_after_s);
  EXPECT_LT(*d.detected_after_s, 0.2);  // the next look of the bench's loop
  ASSERT_EQ(b.s.segments.size(), 2u);
  EXPECT_FALSE(b.s.segments[0].complete);  // the killed one wrote no digest
  EXPECT_TRUE(b.s.segments[1].complete);
  EXPECT_EQ(b.s.segments[1].before_first, 40u);
  EXPECT_EQ(b.s.samples, 120u);
  EXPECT_EQ(b.s.digest, "abc");
  const nlohmann::json j = b.summary_json();
  EXPECT_EQ(j["service_deaths"][0]["signal"], 9);
  EXPECT_EQ(j["recording_segments"][1]["file"], (fs::path(b.opts.out_dir) / "recording-1.mcap").string());
  // the new monitor left on STOP with the others: nobody needed SIGTERM
  EXPECT_TRUE(b.launcher.terminated.empty());
  EXPECT_EQ(b.s.processes[0].pid, 1004);
  EXPECT_EQ(b.s.processes[0].exit_code, 0);
  // the killed segment's counts are unknown, not 0
  EXPECT_TRUE(j["recording_segments"][0]["samples"].is_null());
  EXPECT_EQ(j["recording_segments"][1]["samples"], 120);
}

// GIVEN the default restart policy WHEN the sensor emulator dies twice THEN each time the bench
// starts a new one with --resume and a participant id of its own (the monitor's restart takes the
// next), and the run goes on to its landing.
TEST(BenchRunTest, AKilledSensorEmulatorIsRestartedWithResumeAndAParticipantIdOfItsOwn) {
  FakeBench b("imu_restart");
  b.all_report(0.5, ServiceState::kReady);
  b.all_report(0.6, ServiceState::kRunning);
  b.transport.at(2.0, [&] { b.launcher.exit(kImu, 137); });
  b.transport.at(3.0, [&] { b.launcher.exit(1004, 137); });  // the restarted one
  b.transport.at(4.0, [&] { b.launcher.exit(kMonitor, 137); });
  b.transport.at(5.0, [&] {
    std::ofstream(fs::path(b.opts.out_dir) / "digest-1.json")
        << R"({"digest": "abc", "samples": 120, "gaps": 0, "before_first": 40})";
  });
  b.lands_at(6.0);
  b.services_exit_on_stop();

  const int rc = b.run();

  EXPECT_EQ(rc, kExitOk) << b.s.message;
  EXPECT_EQ(b.s.verdict, Verdict::kLanded);
  ASSERT_EQ(b.launcher.spawned.size(), 7u);
  const auto value_of = [](const std::vector<std::string>& argv, const std::string& option) -> std::string {
    const auto it = std::find(argv.begin(), argv.end(), option);
    return it == argv.end() || it + 1 == argv.end() ? "<none>" : *(it + 1);
  };
  const auto has = [](const std::vector<std::string>& argv, const std::string& flag) {
    return std::find(argv.begin(), argv.end(), flag) != argv.end();
  };
  for (std::size_t k = 0; k < 4; ++k) {  // the first processes: neither
    EXPECT_FALSE(has(b.launcher.spawned[k], "--resume") || has(b.launcher.spawned[k], "--participant-id"));
  }
  for (std::size_t k : {4u, 5u}) {
    EXPECT_EQ(b.launcher.spawned[k][0], "/opt/lunar/bin/lunar-imu");
    EXPECT_TRUE(has(b.launcher.spawned[k], "--resume"));
  }
  EXPECT_EQ(value_of(b.launcher.spawned[4], "--participant-id"), "101");
  EXPECT_EQ(value_of(b.launcher.spawned[5], "--participant-id"), "102");
  EXPECT_EQ(b.launcher.spawned[6][0], "/opt/lunar/bin/lunar-monitor");
  EXPECT_FALSE(has(b.launcher.spawned[6], "--resume"));
  EXPECT_EQ(value_of(b.launcher.spawned[6], "--participant-id"), "103");
  EXPECT_EQ(value_of(b.launcher.spawned[6], "--segment"), "1");
  ASSERT_EQ(b.s.deaths.size(), 3u);
  EXPECT_EQ(b.s.deaths[0].service, "imu");
  EXPECT_EQ(b.s.deaths[0].action, "restarted");
  EXPECT_EQ(b.s.deaths[0].new_pid, 1004);
  EXPECT_EQ(b.s.deaths[0].segment, 0);  // a segment is the monitor's
  EXPECT_EQ(b.s.deaths[1].pid, 1004);
  EXPECT_EQ(b.s.deaths[1].action, "restarted");
  EXPECT_EQ(b.s.deaths[2].service, "monitor");
  EXPECT_EQ(b.s.deaths[2].segment, 1);
}

// GIVEN restarts that took every participant id a restart may have (19) WHEN the sensor
// emulator dies once more THEN it is not restarted and the run ends failed saying why.
TEST(BenchRunTest, ARestartBeyondTheLastParticipantIdFailsTheRunSayingSo) {
  FakeBench b("ids_used_up");
  b.sc.restart.max_restarts = 10;
  b.all_report(0.5, ServiceState::kReady);
  b.all_report(0.6, ServiceState::kRunning);
  // the monitor 10 times, then the sensor emulator 9 times, then once more
  pid_t monitor = kMonitor;
  pid_t imu = kImu;
  pid_t next = 1004;
  for (int k = 0; k < 20; ++k) {
    b.transport.at(1.0 + 0.2 * k, [&, k] {
      if (k < 10) {
        b.launcher.exit(monitor, 137);
        monitor = next++;
      } else {
        b.launcher.exit(imu, 137);
        imu = next++;
      }
    });
  }
  b.services_exit_on_stop();

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.launcher.spawned.size(), 4u + 19u);
  EXPECT_NE(b.s.message.find("not restarted: the run's 19 restarts took every RTPS participant id a restart may "
                             "have, 101 to 119"),
            std::string::npos)
      << b.s.message;
  ASSERT_EQ(b.s.deaths.size(), 20u);
  EXPECT_EQ(b.s.deaths.back().action, "failed");
}

// GIVEN `restart: monitor: fail`, or restarts used up WHEN the monitor dies THEN the run ends
// failed naming it.
TEST(BenchRunTest, AMonitorDeathFailsTheRunWhenThePolicySaysFailOrItsRestartsAreUsedUp) {
  for (const bool used_up : {false, true}) {
    FakeBench b(used_up ? "restarts_used_up" : "policy_fail");
    b.sc.restart.monitor = used_up;
    b.sc.restart.max_restarts = 0;
    b.all_report(0.5, ServiceState::kReady);
    b.transport.at(3.0, [&] { b.launcher.exit(kMonitor, 137); });
    b.services_exit_on_stop();

    const int rc = b.run();

    EXPECT_EQ(rc, kExitServiceFailed);
    EXPECT_EQ(b.s.verdict, Verdict::kFailed);
    EXPECT_EQ(b.s.message.rfind("lunar-monitor (pid 1000) died with exit code 137 (signal 9); see ", 0), 0u)
        << b.s.message;
    EXPECT_EQ(b.s.message.find("restart.max_restarts 0") != std::string::npos, used_up) << b.s.message;
    EXPECT_EQ(b.launcher.spawned.size(), 4u);  // none restarted
  }
}

// A kill_service fault in process, or of a service the run does not have: refused at start.
TEST(BenchRunTest, AKillServiceFaultThatCannotApplyIsRefusedNamingTheFault) {
  FakeBench b("kill_checks");
  FaultConfig kill;
  kill.type = "kill_service";
  kill.service = "guidance";
  b.sc.faults.push_back(kill);
  EXPECT_NO_THROW(check_service_faults(b.opts, b.sc));
  b.opts.guidance = "can:vcan0";
  try {
    check_service_faults(b.opts, b.sc);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), b.sc.file +
                                         ": faults[0].service = guidance: not a service of this run "
                                         "(monitor, plant, imu, can-bridge)");
  }
  b.opts.guidance = "dds";
  b.opts.inprocess = true;
  try {
    check_service_faults(b.opts, b.sc);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              b.sc.file + ": faults[0].type = kill_service: needs the services as processes (not --inprocess)");
  }
}

TEST(BenchRunTest, AFailedHeartbeatEndsTheRunNamingTheService) {
  FakeBench b("failed");
  b.all_report(0.5, ServiceState::kReady);
  b.all_report(0.6, ServiceState::kRunning);
  b.transport.at(
      2.0, [&] { b.transport.heartbeat("guidance", ServiceState::kFailed, "IMU watchdog: no sample for 0.5 s"); });
  b.services_exit_on_stop();
  b.transport.on_control = [&, stop = b.transport.on_control](const ControlMessage& m) {
    if (m.command == ControlCommand::kStop) {
      b.launcher.exit(kGuidance, 1);  // a failed service exits non-zero
    }
    stop(m);
  };

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.verdict, Verdict::kFailed);
  EXPECT_EQ(b.s.message, "lunar-guidance failed: IMU watchdog: no sample for 0.5 s");
  EXPECT_EQ(b.sent_commands(), (std::vector<ControlCommand>{ControlCommand::kStart, ControlCommand::kStop}));
  EXPECT_NEAR(b.transport.sent[1].first, 2.0, 1e-9);
  EXPECT_EQ(b.transport.sent[1].second.sim_time_ns, 0);  // no end: the services leave at once
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 0, 1}));
  EXPECT_FALSE(b.s.touchdown);
}

// GIVEN services that heartbeat every 250 ms WHEN the sensor emulator's stop at 2 s and the
// plant's at 2.5 s (blocked behind it) THEN the run ends failed once the emulator was silent for
// --heartbeat-timeout-s, naming it, the one silent first; the others are stopped.
TEST(BenchRunTest, AServiceWhoseHeartbeatsStopIsNamedAsStalled) {
  FakeBench b("stalled");
  b.opts.heartbeat_timeout_s = 5.0;
  b.all_report(0.5, ServiceState::kReady);
  b.heartbeat_every_250ms(
      200, [](const std::string& n, double t) { return (n == "imu" && t > 2.0) || (n == "plant" && t > 2.5); });
  b.services_exit_on_stop();

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.verdict, Verdict::kFailed);
  EXPECT_EQ(b.s.message.rfind("lunar-imu (pid 1002) stalled: no heartbeat for 5.", 0), 0u) << b.s.message;
  EXPECT_NE(b.s.message.find("its last at sim t = 1.850 s"), std::string::npos) << b.s.message;
  // ended within a loop's period of the limit: the last heartbeat at 1.85 s, + 5 s
  EXPECT_NEAR(b.transport.sent.back().first, 6.85, 0.15);
}

// GIVEN the flight computer stopped (SIGSTOP) at 2 s while it held a shared-memory port, so that
// the bench's own look is held 10 s behind it (a DDS call waiting on that port's mutex), and the
// plant giving up on its command at 17 s (its lockstep timeout) WHEN the bench looks again THEN it
// names the stopped one as stalled at once, not the plant that waited for it, and continues it.
TEST(BenchRunTest, AStoppedServiceIsNamedStalledEvenAfterTheBenchWasHeldBehindIt) {
  FakeBench b("stopped");
  b.opts.heartbeat_timeout_s = 5.0;
  b.all_report(0.5, ServiceState::kReady);
  b.heartbeat_every_250ms(100, [](const std::string& n, double t) { return n == "guidance" && t >= 2.0; });
  b.transport.at(2.0, [&b] { b.launcher.stop(kGuidance); });
  b.transport.at(3.0, [&b] { b.clock.advance(10.0); });
  b.transport.at(17.0, [&b] {
    b.transport.heartbeat("plant", ServiceState::kFailed,
                          "lockstep stalled: no ThrustCommand from the flight computer");
  });
  b.services_exit_on_stop();

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.message.rfind("lunar-guidance (pid 1003) stalled: no heartbeat for 1", 0), 0u) << b.s.message;
  EXPECT_NE(b.s.message.find("its last at sim t = 1.850 s; the process is stopped (SIGSTOP)"), std::string::npos)
      << b.s.message;
  EXPECT_NEAR(b.transport.sent.back().first, 13.0, 0.15);  // the first look after the hold
  EXPECT_EQ(b.launcher.resumed, (std::vector<pid_t>{kGuidance}));
}

// GIVEN the flight computer silent (hung, not stopped) from 2 s and the plant reporting its
// lockstep timeout on the same look that finds the silence over the limit THEN the stalled one is
// named: the plant only gave up waiting for it.
TEST(BenchRunTest, AStallSeenWithTheFailureItCausedIsNamedFirst) {
  FakeBench b("stall_first");
  b.opts.heartbeat_timeout_s = 5.0;
  b.all_report(0.5, ServiceState::kReady);
  b.heartbeat_every_250ms(100, [](const std::string& n, double t) { return n == "guidance" && t >= 2.0; });
  b.transport.at(6.9, [&b] {
    b.transport.heartbeat("plant", ServiceState::kFailed,
                          "lockstep stalled: no ThrustCommand from the flight computer");
  });
  b.services_exit_on_stop();

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.message.rfind("lunar-guidance (pid 1003) stalled: no heartbeat for 5.", 0), 0u) << b.s.message;
  EXPECT_EQ(b.s.message.find("SIGSTOP"), std::string::npos) << b.s.message;
  EXPECT_TRUE(b.launcher.resumed.empty());
}

TEST(BenchRunTest, RunTimeoutFailsTheRun) {
  // GIVEN services that run but never report an end
  FakeBench b("timeout");
  b.opts.run_timeout_s = 30.0;
  b.all_report(0.5, ServiceState::kReady);
  b.services_exit_on_stop();

  const int rc = b.run();

  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.s.verdict, Verdict::kFailed);
  EXPECT_EQ(b.s.message, "run timed out after 30 s of wall time");
  EXPECT_GT(b.s.run_wall_time_s, 30.0);
  EXPECT_LT(b.s.run_wall_time_s, 30.2);
  EXPECT_EQ(b.sent_commands(), (std::vector<ControlCommand>{ControlCommand::kStart, ControlCommand::kStop}));
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 0, 0}));

  // Without --timeout-s the limit is the scenario's duration plus 60 s, at least 120 s.
  FakeBench d("timeout_default");
  d.all_report(0.5, ServiceState::kReady);
  d.services_exit_on_stop();
  EXPECT_EQ(d.run(), kExitServiceFailed);
  EXPECT_EQ(d.s.message, "run timed out after 120 s of wall time");
  EXPECT_GT(d.s.run_wall_time_s, 120.0);
  EXPECT_LT(d.s.run_wall_time_s, 120.2);
}

TEST(BenchRunTest, ShutdownRequestAbortsTheRunAndStopsEveryProcess) {
  // GIVEN SIGINT at 2 s and services that only stop on SIGTERM
  FakeBench b("sigint");
  b.all_report(0.5, ServiceState::kReady);
  b.transport.at(2.0, [&] { b.transport.request_shutdown(); });

  const int rc = b.run();

  EXPECT_EQ(rc, kExitLimitFailed);
  EXPECT_EQ(b.s.verdict, Verdict::kAborted);
  EXPECT_EQ(b.s.message, "interrupted by signal");
  EXPECT_EQ(b.sent_commands(), (std::vector<ControlCommand>{ControlCommand::kStart, ControlCommand::kStop}));
  EXPECT_EQ(b.launcher.terminated, (std::vector<pid_t>{kMonitor, kPlant, kImu, kGuidance}));
  EXPECT_TRUE(b.launcher.killed.empty());
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 0, 0}));
  EXPECT_EQ(b.summary_json()["verdict"], "aborted");

  // During discovery: no START, no STOP, everything stopped.
  FakeBench d("sigint_discovery");
  d.transport.at(1.0, [&] { d.transport.request_shutdown(); });
  EXPECT_EQ(d.run(), kExitLimitFailed);
  EXPECT_EQ(d.s.verdict, Verdict::kAborted);
  EXPECT_EQ(d.s.message, "interrupted during discovery");
  EXPECT_TRUE(d.transport.sent.empty());
  EXPECT_EQ(d.launcher.terminated, (std::vector<pid_t>{kMonitor, kPlant, kImu, kGuidance}));
}

TEST(BenchRunTest, DigestGapsFailALockstepRunButNotARealTimeOne) {
  const auto fly = [](FakeBench& b) {
    b.all_report(0.5, ServiceState::kReady);
    b.lands_at(1.0);
    b.services_exit_on_stop();
    // the monitor writes its digest when it exits
    b.transport.at(1.2, [&b] {
      std::ofstream(fs::path(b.opts.out_dir) / "digest.json") << R"({"digest": "9f3a", "samples": 1000, "gaps": 3})";
    });
    return b.run();
  };
  FakeBench lockstep("gaps_lockstep");
  EXPECT_EQ(fly(lockstep), kExitServiceFailed);
  EXPECT_EQ(lockstep.s.verdict, Verdict::kFailed);
  EXPECT_EQ(lockstep.s.message, "the monitor found 3 samples missing (see digest.json)");
  EXPECT_EQ(lockstep.s.gaps, 3u);
  EXPECT_EQ(lockstep.s.samples, 1000u);
  EXPECT_EQ(lockstep.s.digest, "9f3a");
  EXPECT_EQ(lockstep.summary_json()["gaps"], 3);

  FakeBench realtime("gaps_realtime");
  realtime.opts.realtime = true;
  EXPECT_EQ(fly(realtime), kExitOk);
  EXPECT_EQ(realtime.s.verdict, Verdict::kLanded);
  EXPECT_EQ(realtime.s.mode, "realtime");
  EXPECT_EQ(realtime.s.gaps, 3u);
  EXPECT_EQ(realtime.launcher.spawned[0].back(), "--realtime");
  // STOP names the plant's last instant in lockstep only: in real time a lost best-effort sample
  // must not hold a service up to its drain timeout
  ASSERT_EQ(lockstep.transport.sent.back().second.command, ControlCommand::kStop);
  EXPECT_EQ(lockstep.transport.sent.back().second.sim_time_ns, 19'005'000'000LL);
  ASSERT_EQ(realtime.transport.sent.back().second.command, ControlCommand::kStop);
  EXPECT_EQ(realtime.transport.sent.back().second.sim_time_ns, 0);
}

// GIVEN the shipped hosts example (plant and sensor emulator on the lander, reached through
// `ip netns exec`; the flight computer and the monitor on the bench's own host) WHEN the bench
// runs THEN each lander service's command line is the host's prefix and then its own, every DDS
// service is given the hosts' participant profile, and the ground's run without a prefix.
TEST(BenchRunTest, AHostsFilePlacesEachServiceAndGivesAllTheHostsProfile) {
  FakeBench b("hosts");
  b.setup.hosts = load_hosts(std::string(LUNAR_SOURCE_DIR) + "/deploy/hosts/netns-example.yaml");
  b.all_report(1.0, ServiceState::kReady);
  b.lands_at(1.5);
  b.services_exit_on_stop();

  EXPECT_EQ(b.run(), kExitOk);

  ASSERT_EQ(b.launcher.spawned.size(), 4u);
  const std::vector<std::string> prefix = {"ip", "netns", "exec", "lunar-lander"};
  for (std::size_t i = 0; i < kServices.size(); ++i) {
    const auto& argv = b.launcher.spawned[i];
    const bool lander = kServices[i] == "plant" || kServices[i] == "imu";
    const std::size_t own = lander ? prefix.size() : 0;
    ASSERT_GT(argv.size(), own + 2);
    EXPECT_EQ(std::vector<std::string>(argv.begin(), argv.begin() + static_cast<std::ptrdiff_t>(own)),
              lander ? prefix : std::vector<std::string>{})
        << kServices[i];
    EXPECT_EQ(argv[own], "/opt/lunar/bin/lunar-" + kServices[i]);
    EXPECT_EQ(std::vector<std::string>(argv.end() - 2, argv.end()),
              (std::vector<std::string>{"--dds-profile", "lunar_hosts_participant"}))
        << kServices[i];
  }
}

TEST(HostsTest, TheExampleParsesAndEachErrorNamesTheFieldAndTheBound) {
  const HostsConfig c = load_hosts(std::string(LUNAR_SOURCE_DIR) + "/deploy/hosts/netns-example.yaml");
  EXPECT_EQ(c.dds_profile, "lunar_hosts_participant");
  EXPECT_EQ(c.prefix_of("plant"), (std::vector<std::string>{"ip", "netns", "exec", "lunar-lander"}));
  EXPECT_EQ(c.prefix_of("imu"), c.prefix_of("plant"));
  EXPECT_TRUE(c.prefix_of("guidance").empty());    // on ground: run []
  EXPECT_TRUE(c.prefix_of("can-bridge").empty());  // not named: the bench's host

  const auto error_of = [](const std::string& text) {
    try {
      parse_hosts(text, "h.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  const std::string ok_hosts = "hosts: {a: {run: [ip, netns, exec, a]}, b: {run: []}}\n";
  EXPECT_EQ(error_of(ok_hosts),
            "h.yaml: dds_profile = <none>: must name the participant profile of the hosts "
            "(deploy/profiles/lunar.xml: lunar_hosts_participant)");
  EXPECT_EQ(error_of("dds_profile: p\n"),
            "h.yaml: hosts = <none>: must be a mapping of host names to {run: [command prefix]}");
  EXPECT_EQ(error_of("dds_profile: p\n" + ok_hosts + "services: {plnt: a}\n"),
            "h.yaml: services.plnt = a: unknown service (monitor, plant, imu, guidance, can-bridge)");
  EXPECT_EQ(error_of("dds_profile: p\n" + ok_hosts + "services: {plant: c}\n"),
            "h.yaml: services.plant = c: must be one of the hosts");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: {a: {run: ssh a}}\n"),
            "h.yaml: hosts.a.run = ssh a: must be a list: the command prefix that runs a command on the host ([] on "
            "the bench's own)");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: {a: {run: [ssh, '']}}\n"),
            "h.yaml: hosts.a.run = \"\": every word must be a non-empty string");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: {a: {run: [], address: 10.0.0.1}}\n"),
            "h.yaml: hosts.a.address = 10.0.0.1: unknown field");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: {'../x': {run: []}}\n"),
            "h.yaml: hosts.../x = ../x: a host's name: letters, digits, '_', '.', '-', at most 64 characters");
  EXPECT_EQ(error_of("dds_profile: p\n" + ok_hosts + "extra: 1\n"), "h.yaml: extra = 1: unknown field");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: {a: }\n"),
            "h.yaml: hosts.a.run = <none>: must be a list: the command prefix that runs a command on the host ([] on "
            "the bench's own)");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: [a, b]\n"),
            "h.yaml: hosts = <a list>: must be a mapping of host names to {run: [command prefix]}");
  EXPECT_EQ(error_of("dds_profile: p\nhosts: {a: {run: []}, a: {run: [x]}}\n"), "h.yaml: hosts.a = a: named twice");
  EXPECT_EQ(error_of("dds_profile: p\n" + ok_hosts + "services: {plant: a, plant: b}\n"),
            "h.yaml: services.plant = b: placed twice");
  EXPECT_EQ(error_of("dds_profile: p\n" + ok_hosts + "services: {plant: [a]}\n"),
            "h.yaml: services.plant = <not a scalar>: must be the name of one of the hosts");
  EXPECT_THROW(load_hosts("/nonexistent/hosts.yaml"), ConfigError);
  EXPECT_EQ(test::config_error_of([] { return load_hosts(std::string(LUNAR_SOURCE_DIR) + "/deploy/hosts"); }),
            std::string(LUNAR_SOURCE_DIR) + "/deploy/hosts: cannot open the hosts file (--hosts): it is a folder");

  // A placed service this run does not have is refused: guidance beside a CAN flight computer,
  // the bridge in a run without one.
  const HostsConfig h = parse_hosts("dds_profile: p\n" + ok_hosts + "services: {guidance: a}\n", "h.yaml");
  RunOptions dds_run;
  EXPECT_NO_THROW(check_hosts(dds_run, h));
  RunOptions can_run;
  can_run.guidance = "can:vcan0";
  try {
    check_hosts(can_run, h);
    ADD_FAILURE() << "guidance placed in a CAN run";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "h.yaml: services.guidance = a: not a service of this run (monitor, plant, imu, can-bridge)");
  }
  const HostsConfig b = parse_hosts("dds_profile: p\n" + ok_hosts + "services: {can-bridge: a}\n", "h.yaml");
  EXPECT_THROW(check_hosts(dds_run, b), ConfigError);
  EXPECT_NO_THROW(check_hosts(can_run, b));
}

TEST(BenchRunTest, StopAllOnTheFakeClockKillsWhatIgnoresSigtermAfterTheGrace) {
  FakeLauncher l;
  FakeClock clock;
  std::string err;
  const pid_t a = l.spawn({"a"}, "/dev/null", err);
  l.exit_on_terminate = false;
  const auto codes = stop_all(l, {a}, kTerminateGraceS, clock);
  EXPECT_EQ(codes.at(a), 137);
  EXPECT_EQ(l.terminated, std::vector<pid_t>{a});
  EXPECT_EQ(l.killed, std::vector<pid_t>{a});
  EXPECT_GE(clock.now_s(), kTerminateGraceS);
  EXPECT_LT(clock.now_s(), kTerminateGraceS + 0.1);
}

}  // namespace
}  // namespace lunar::bench

namespace lunar::bench {
namespace {

// GIVEN a secured run (the adapter resolved a security folder) with a board on CAN and the
// monitor killed once WHEN the services start and the monitor restarts THEN every DDS service,
// the restarted monitor too, is given --secure DIR, and the board emulator (no DDS) is not.
TEST(BenchRunTest, EveryDdsServiceAndARestartedMonitorAreGivenTheSecurityFolder) {
  FakeBench b("secure");
  b.setup.security_dir = "/var/lib/lunar/security";
  b.opts.guidance = "can:vcan0";
  b.opts.board_emu = true;
  b.all_report(0.5, ServiceState::kReady);
  b.transport.at(0.5, [&] { b.transport.heartbeat("can-bridge", ServiceState::kReady); });
  b.transport.at(1.0, [&] { b.launcher.exit(kMonitor, 137); });
  b.lands_at(3.0);
  b.services_exit_on_stop();

  b.run();

  ASSERT_EQ(b.launcher.spawned.size(), 6u);  // monitor, plant, imu, board emulator, bridge, monitor again
  const auto secured = [](const std::vector<std::string>& argv) {
    for (std::size_t i = 0; i + 1 < argv.size(); ++i) {
      if (argv[i] == "--secure") {
        return argv[i + 1];
      }
    }
    return std::string();
  };
  for (std::size_t i = 0; i < b.launcher.spawned.size(); ++i) {
    const auto& argv = b.launcher.spawned[i];
    const bool emu = argv[0].find("lunar-board-emu") != std::string::npos;
    EXPECT_EQ(secured(argv), emu ? "" : "/var/lib/lunar/security") << argv[0] << " (spawn " << i << ")";
  }
  EXPECT_NE(b.launcher.spawned[5][0].find("lunar-monitor"), std::string::npos);
}

TEST(BenchRunTest, ABoardOnCanReplacesGuidanceBehindTheBridgeAndTheEmulatorIsStoppedLast) {
  // GIVEN --guidance can:vcan0 --board-emu --board-can vcan1 and a bridge argument
  FakeBench b("can");
  b.opts.guidance = "can:vcan0";
  b.opts.board_emu = true;
  b.opts.board_can = "vcan1";
  b.opts.bridge_args = {"--cycle-timeout-ms", "200"};
  constexpr pid_t kBoardEmu = 1003, kBridge = 1004;
  // the bridge waits for the board's heartbeat first; the board emulator has no DDS heartbeat
  b.transport.at(0.5, [&] {
    for (const char* n : {"monitor", "plant", "imu"}) {
      b.transport.heartbeat(n, ServiceState::kReady);
    }
    b.transport.heartbeat("can-bridge", ServiceState::kStarting,
                          "waiting for the board's heartbeat (CAN id 0x100) on vcan0");
  });
  b.transport.at(1.0, [&] { b.transport.heartbeat("can-bridge", ServiceState::kReady); });
  b.lands_at(1.5);
  // on STOP the DDS services exit; the board emulator only on SIGTERM (a board does not stop)
  b.transport.on_control = [&](const ControlMessage& m) {
    if (m.command == ControlCommand::kStop) {
      b.transport.at(b.clock.now_s() + 0.2, [&] {
        for (pid_t p : {kMonitor, kPlant, kImu, kBridge}) {
          b.launcher.exit(p, 0);
        }
      });
    }
  };

  const int rc = b.run();

  // THEN monitor, plant, imu, the board emulator (its bus and flight file only), then the bridge
  // (the flight file for the board's rates, the bench's options, its bus and its extra arguments)
  ASSERT_EQ(b.launcher.spawned.size(), 5u);
  EXPECT_EQ(b.launcher.spawned[3],
            (std::vector<std::string>{"/opt/lunar/bin/lunar-board-emu", "--can", "vcan1", "--flight", b.sc.flight_file,
                                      "--stats", (fs::path(b.opts.out_dir) / "board-emu-stats.json").string()}));
  EXPECT_EQ(b.launcher.spawned[4],
            (std::vector<std::string>{"/opt/lunar/bin/lunar-can-bridge", "--flight", b.sc.flight_file, "--domain", "7",
                                      "--profiles", "/etc/lunar/profiles.xml", "--out", b.opts.out_dir, "--run-id",
                                      "42", "--can", "vcan0", "--cycle-timeout-ms", "200"}));
  for (const auto& argv : b.launcher.spawned) {
    EXPECT_NE(argv[0], "/opt/lunar/bin/lunar-guidance");
  }
  // START only once the bridge had the board; the run lands; the emulator terminated, exit 0
  ASSERT_GE(b.transport.sent.size(), 2u);
  EXPECT_DOUBLE_EQ(b.transport.sent[0].first, 1.0);
  EXPECT_EQ(rc, kExitOk);
  EXPECT_EQ(b.s.verdict, Verdict::kLanded);
  EXPECT_EQ(b.launcher.terminated, (std::vector<pid_t>{kBoardEmu}));
  EXPECT_EQ(b.exit_codes(), (std::vector<std::optional<int>>{0, 0, 0, 0, 0}));
  EXPECT_EQ(b.summary_json()["processes"][3]["name"], "board-emu");
  EXPECT_EQ(b.summary_json()["processes"][4]["name"], "can-bridge");
}

TEST(BenchRunTest, CanFdGivesTheBridgeAndTheEmulatorTheFdMessageSet) {
  // GIVEN --guidance can:vcan0 --board-emu --can-fd
  FakeBench b("can-fd");
  b.opts.guidance = "can:vcan0";
  b.opts.board_emu = true;
  b.opts.can_fd = true;
  b.transport.at(0.5, [&] {
    for (const char* n : {"monitor", "plant", "imu", "can-bridge"}) {
      b.transport.heartbeat(n, ServiceState::kReady);
    }
  });
  b.lands_at(1.5);
  b.transport.on_control = [&](const ControlMessage& m) {
    if (m.command == ControlCommand::kStop) {
      b.transport.at(b.clock.now_s() + 0.2, [&] {
        for (pid_t p : {kMonitor, kPlant, kImu, pid_t{1004}}) {
          b.launcher.exit(p, 0);
        }
      });
    }
  };
  EXPECT_EQ(b.run(), kExitOk);
  // THEN both ends get --fd: the emulator after its own options, the bridge after its bus
  ASSERT_EQ(b.launcher.spawned.size(), 5u);
  EXPECT_EQ(
      b.launcher.spawned[3],
      (std::vector<std::string>{"/opt/lunar/bin/lunar-board-emu", "--can", "vcan0", "--flight", b.sc.flight_file,
                                "--stats", (fs::path(b.opts.out_dir) / "board-emu-stats.json").string(), "--fd"}));
  EXPECT_EQ(b.launcher.spawned[4],
            (std::vector<std::string>{"/opt/lunar/bin/lunar-can-bridge", "--flight", b.sc.flight_file, "--domain", "7",
                                      "--profiles", "/etc/lunar/profiles.xml", "--out", b.opts.out_dir, "--run-id",
                                      "42", "--can", "vcan0", "--fd"}));
}

TEST(BenchRunTest, AMissingBoardIsNamedWhenDiscoveryTimesOut) {
  FakeBench b("can-no-board");
  b.opts.guidance = "can:can0";
  b.opts.discovery_timeout_s = 3.0;
  b.transport.at(0.5, [&] {
    for (const char* n : {"monitor", "plant", "imu"}) {
      b.transport.heartbeat(n, ServiceState::kReady);
    }
    b.transport.heartbeat("can-bridge", ServiceState::kStarting,
                          "waiting for the board's heartbeat (CAN id 0x100) on can0");
  });
  const int rc = b.run();
  EXPECT_EQ(rc, kExitServiceFailed);
  EXPECT_EQ(b.launcher.spawned.size(), 4u);  // no emulator: a real board must answer
  EXPECT_EQ(b.s.message,
            "discovery timed out after 3 s: can-bridge: waiting for the board's heartbeat (CAN id 0x100) on can0");
}

TEST(BenchRunTest, TheGuidanceOptionIsCheckedWithItsBound) {
  RunOptions o;
  EXPECT_EQ(guidance_can_interface(o), "");
  o.guidance = "can:vcan0";
  EXPECT_EQ(guidance_can_interface(o), "vcan0");
  for (const char* bad : {"can:", "cann:vcan0", "udp", "can:interface-name-too-long"}) {
    o.guidance = bad;
    try {
      (void)guidance_can_interface(o);
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("--guidance " + std::string(bad) + ": must be dds or can:IFACE"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace lunar::bench
