// The lockstep protocol of lunar/dds/lockstep.hpp (run control, the end of a run, waits) and the
// endpoint features it relies on (Reader::wake_from, the Waker's spin), between two real
// participants on the loopback profile.
#include "lunar/dds/lockstep.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "lunar/common/errors.hpp"

namespace lunar::dds {
namespace {

using namespace std::chrono_literals;

// 206-231: apart from the integration tests' benches (20-169) and dds_test (180-205). Two test
// processes may still share a domain: the run id and the topic names carry the process id.
int test_domain() {
  return 206 + static_cast<int>(::getpid() % 26);
}
const std::uint64_t kRun = 1'000'000 + static_cast<std::uint64_t>(::getpid());
std::string topic(const char* name) {
  return std::string("test/") + name + "/" + std::to_string(::getpid());
}

ParticipantOptions options(const std::string& name) {
  return {test_domain(), std::string(LUNAR_SOURCE_DIR) + "/deploy/profiles/lunar.xml", "lunar_participant", name};
}

msg::BenchControl control(msg::BenchCommand cmd, std::uint64_t run_id, std::int64_t t_ns = 0) {
  msg::BenchControl c;
  c.command(cmd);
  c.run_id(run_id);
  c.header().sim_time_ns(t_ns);
  c.header().source("bench");
  return c;
}

/// A bench side (control writer) and a service side (RunControl, Lockstep) in one process.
struct Harness {
  Waker bench_waker;
  Waker waker;
  ShutdownSignal shutdown{&waker};
  Participant bench{options("bench")};
  Participant service{options("service")};
  Writer<msg::BenchControl> control_w{bench, "lunar_control_writer", &bench_waker};
  std::vector<msg::BenchCommand> handled;
  RunControl control{service, kRun, &waker, [this](const msg::BenchControl& c) { handled.push_back(c.command()); }};
  HeartbeatPublisher heartbeat{service, "service", &waker};
  Lockstep lockstep{waker, shutdown, control, heartbeat, Lockstep::Role::kFollower, LockstepTuning{0ns, 300ms}};

  Harness() {
    EXPECT_TRUE(bench_waker.wait_for([&] { return control_w.matched() >= 1; }, 10s));
  }
  void send(const msg::BenchControl& c) {
    msg::BenchControl copy = c;
    ASSERT_TRUE(control_w.write(copy));
  }
};

TEST(LockstepTest, RunControlTakesOnlyItsRunAndHandsOnOperatorCommands) {
  Harness h;
  h.send(control(msg::CMD_STOP, kRun + 1));  // another run's STOP: ignored
  h.send(control(msg::CMD_ARM, kRun));
  h.send(control(msg::CMD_START, kRun));
  ASSERT_EQ(h.lockstep.await([&] { return h.control.started(); }, 10s), Lockstep::Wait::kReady);
  EXPECT_FALSE(h.control.stop_requested());
  EXPECT_FALSE(h.lockstep.ended());
  ASSERT_EQ(h.handled.size(), 1u);
  EXPECT_EQ(h.handled[0], msg::CMD_ARM);
}

TEST(LockstepTest, StopNamingTheLastInstantWaitsUntilTheServiceProcessedIt) {
  Harness h;
  h.send(control(msg::CMD_START, kRun));
  h.send(control(msg::CMD_STOP, kRun, 80'000'000'000));
  ASSERT_EQ(h.lockstep.await([&] { return h.control.stop_requested(); }, 10s), Lockstep::Wait::kReady);
  // A follower's waits go on after it: its inputs up to the last instant are still coming.
  EXPECT_FALSE(h.lockstep.interrupted());
  EXPECT_EQ(h.lockstep.await([] { return false; }, 200ms), Lockstep::Wait::kTimedOut);
  ASSERT_TRUE(h.control.stop_at_ns().has_value());
  EXPECT_EQ(*h.control.stop_at_ns(), 80'000'000'000);
  EXPECT_FALSE(h.lockstep.finished(79'995'000'000));  // one bus step short of the end
  EXPECT_TRUE(h.lockstep.finished(80'000'000'000));
  EXPECT_FALSE(h.lockstep.drain_timed_out());
  EXPECT_EQ(h.lockstep.exit_code(""), kExitOk);
  // A writer whose samples were not all acknowledged: the recording may lack them.
  EXPECT_EQ(h.lockstep.exit_code("lunar/ImuSample"), kExitServiceFailed);
}

TEST(LockstepTest, TheTimeSourceLeavesAtAnyStop) {
  Harness h;
  Lockstep plant{h.waker, h.shutdown, h.control, h.heartbeat, Lockstep::Role::kTimeSource, LockstepTuning{}};
  h.send(control(msg::CMD_STOP, kRun, 80'000'000'000));
  EXPECT_EQ(plant.await([] { return false; }, 10s), Lockstep::Wait::kEnded);
  EXPECT_TRUE(plant.interrupted());
  EXPECT_TRUE(plant.ended());
}

TEST(LockstepTest, StopWithoutAnInstantEndsAtOnceAndADrainHasABound) {
  {
    Harness h;
    h.send(control(msg::CMD_STOP, kRun));  // a failed run: no instant
    EXPECT_EQ(h.lockstep.await([] { return false; }, 10s), Lockstep::Wait::kEnded);
    EXPECT_FALSE(h.control.stop_at_ns().has_value());
    EXPECT_TRUE(h.lockstep.finished(-1));
  }
  {
    Harness h;
    h.send(control(msg::CMD_STOP, kRun, 5'000'000));
    ASSERT_EQ(h.lockstep.await([&] { return h.control.stop_requested(); }, 10s), Lockstep::Wait::kReady);
    const auto t0 = std::chrono::steady_clock::now();
    while (!h.lockstep.finished(0)) {  // the inputs never come: leaves after drain_timeout
      std::this_thread::sleep_for(10ms);
      ASSERT_LT(std::chrono::steady_clock::now() - t0, 5s);
    }
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 300ms);
    // Leaving short of the run's end fails the service (and with it the run).
    EXPECT_TRUE(h.lockstep.drain_timed_out());
    EXPECT_EQ(h.lockstep.exit_code(""), kExitServiceFailed);
  }
}

TEST(LockstepTest, AwaitStartReportsReadinessThenReturnsOnStart) {
  Harness h;
  Reader<msg::Heartbeat> hb_r(h.bench, "lunar_heartbeat_reader", &h.bench_waker);
  std::thread bench([&] {
    // The bench starts the run once the service says READY.
    msg::Heartbeat hb;
    bool ready = false;
    const auto t0 = std::chrono::steady_clock::now();
    while (!ready && std::chrono::steady_clock::now() - t0 < 10s) {
      h.bench_waker.wait_for([&] { return hb_r.queued() > 0; }, 100ms);
      while (hb_r.pop(hb)) {
        ready = ready || hb.state() == msg::PROC_READY;
      }
    }
    h.send(control(msg::CMD_START, kRun));
  });
  int calls = 0;
  EXPECT_TRUE(h.lockstep.await_start([&] { return ++calls < 3 ? std::string(" the plant") : std::string(); }, 30s));
  bench.join();
  EXPECT_GE(calls, 3);
  EXPECT_TRUE(h.control.started());
}

TEST(LockstepTest, AwaitTimesOutWithoutAnswer) {
  Harness h;
  EXPECT_FALSE(h.lockstep.await_start([] { return std::string(); }, 200ms));  // no START
  EXPECT_FALSE(h.control.started());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(h.lockstep.await([] { return false; }, 200ms), Lockstep::Wait::kTimedOut);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 200ms);
}

TEST(LockstepTest, ReaderWakesOnlyFromTheAwaitedInstant) {
  Waker w_waker;
  Waker waker;
  Participant a(options("a"));
  Participant b(options("b"));
  Writer<msg::ImuSample> w(a, "lunar_lockstep_writer", &w_waker, topic("ImuSample"));
  Reader<msg::ImuSample> r(b, "lunar_lockstep_reader", &waker, topic("ImuSample"));
  ASSERT_TRUE(waker.wait_for([&] { return w.matched() == 1 && r.matched() == 1; }, 10s));
  const auto write = [&](std::int64_t t_ns) {
    msg::ImuSample s;
    s.sensor("imu");
    s.header().sim_time_ns(t_ns);
    ASSERT_TRUE(w.write(s));
  };
  // Waiting for t = 20 ms: the samples at 5, 10 and 15 ms are queued but wake no one.
  r.wake_from(20'000'000);
  int evaluations = 0;
  std::thread writer([&] {
    std::this_thread::sleep_for(50ms);
    write(5'000'000);
    write(10'000'000);
    write(15'000'000);
  });
  EXPECT_FALSE(waker.wait_for(
      [&] {
        ++evaluations;
        return false;
      },
      400ms));
  writer.join();
  EXPECT_EQ(evaluations, 2);  // before waiting and at the timeout: no wake-up in between
  EXPECT_EQ(r.queued(), 3u);
  write(20'000'000);
  EXPECT_TRUE(waker.wait_for([&] { return r.queued() == 4; }, 10s));

  // The control: without a threshold every sample wakes the waiter.
  r.wake_always();
  evaluations = 0;
  std::thread writer2([&] {
    std::this_thread::sleep_for(50ms);
    write(25'000'000);
  });
  EXPECT_TRUE(waker.wait_for(
      [&] {
        ++evaluations;
        return r.queued() == 5;
      },
      10s));
  writer2.join();
  EXPECT_GE(evaluations, 2);
}

TEST(LockstepTest, SpinSeesAnAnswerWithoutBlocking) {
  Waker waker;
  std::atomic<bool> flag{false};
  std::thread t([&] {
    std::this_thread::sleep_for(2ms);
    flag = true;  // no notify: only the spin (or the timeout) can see it
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(waker.wait_for([&] { return flag.load(); }, 5s, 500ms));
  t.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

TEST(LockstepTest, SpinFromTheEnvironmentIsCheckedWithItsBound) {
  ASSERT_EQ(::setenv("LUNAR_LOCKSTEP_SPIN_US", "25", 1), 0);
  EXPECT_EQ(lockstep_tuning_from_env().spin, 25us);
  ASSERT_EQ(::setenv("LUNAR_LOCKSTEP_SPIN_US", "-3", 1), 0);
  try {
    (void)lockstep_tuning_from_env();
    FAIL() << "a negative spin was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("LUNAR_LOCKSTEP_SPIN_US"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[0, 100000]"), std::string::npos);
  }
  ASSERT_EQ(::unsetenv("LUNAR_LOCKSTEP_SPIN_US"), 0);
  EXPECT_EQ(lockstep_tuning_from_env().spin, 0us);
}

}  // namespace
}  // namespace lunar::dds
