#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "lunar/common/errors.hpp"
#include "lunar/dds/endpoints.hpp"

namespace lunar::dds {
namespace {

using namespace std::chrono_literals;

// Each test process uses its own domain so tests running side by side never meet: 180-205, above
// the integration tests' benches (pick_domain: 20-169, the hil runs: 11; a bench's BenchControl
// once reached this test's late joiner when the ranges overlapped) and below lockstep_test's.
int test_domain() {
  return 180 + static_cast<int>(::getpid() % 26);
}

ParticipantOptions options(const std::string& name) {
  return {test_domain(), std::string(LUNAR_SOURCE_DIR) + "/deploy/profiles/lunar.xml", "lunar_participant", name};
}

TEST(DdsTest, ReliableSamplesArriveInOrderBetweenTwoParticipants) {
  Waker waker;
  Participant a(options("a"));
  Participant b(options("b"));
  Writer<msg::ImuSample> w(a, "lunar_lockstep_writer", &waker);
  Reader<msg::ImuSample> r(b, "lunar_lockstep_reader", &waker);
  ASSERT_TRUE(waker.wait_for([&] { return w.matched() == 1 && r.matched() == 1; }, 10s));
  for (std::uint32_t i = 1; i <= 500; ++i) {
    msg::ImuSample s;
    s.sensor("imu");
    s.header().seq(i);
    s.header().sim_time_ns(static_cast<std::int64_t>(i) * 5'000'000);
    s.dv_B_mps({0.1 * i, 0.0, -1.0});
    ASSERT_TRUE(w.write(s));
  }
  ASSERT_TRUE(waker.wait_for([&] { return r.received() == 500; }, 10s));
  std::vector<msg::ImuSample> got;
  r.take_all(got);
  ASSERT_EQ(got.size(), 500u);
  for (std::uint32_t i = 0; i < 500; ++i) {
    EXPECT_EQ(got[i].header().seq(), i + 1);
    EXPECT_DOUBLE_EQ(got[i].dv_B_mps()[0], 0.1 * (i + 1));
  }
  EXPECT_TRUE(w.wait_for_acks(5.0));
}

TEST(DdsTest, StampedSamplesCarryTheirWritingAndReceiptWallTimes) {
  Waker waker;
  Participant a(options("a"));
  Participant b(options("b"));
  Writer<msg::ImuSample> w(a, "lunar_lockstep_writer", &waker);
  Reader<msg::ImuSample> r(b, "lunar_lockstep_reader", &waker);
  r.stamp_receipts();
  ASSERT_TRUE(waker.wait_for([&] { return w.matched() == 1 && r.matched() == 1; }, 10s));
  const auto unix_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const std::int64_t before = unix_ns();
  for (std::uint32_t i = 1; i <= 20; ++i) {
    msg::ImuSample s;
    s.header().seq(i);
    ASSERT_TRUE(w.write(s));
  }
  ASSERT_TRUE(waker.wait_for([&] { return r.received() == 20; }, 10s));
  const std::int64_t after = unix_ns();
  std::vector<msg::ImuSample> got;
  std::vector<std::int64_t> rx;
  std::vector<std::int64_t> src;
  r.take_all(got, &rx, &src);
  ASSERT_EQ(got.size(), 20u);
  ASSERT_EQ(rx.size(), 20u);
  ASSERT_EQ(src.size(), 20u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    // both on the system clock, the writing first
    EXPECT_GE(src[i], before - 1'000'000) << i;
    EXPECT_LE(src[i], rx[i]) << i;
    EXPECT_LE(rx[i], after + 1'000'000) << i;
    if (i > 0) {
      EXPECT_GE(src[i], src[i - 1]) << i;
    }
  }
}

TEST(DdsTest, TransientLocalControlReachesALateJoiner) {
  Waker waker;
  Participant a(options("a"));
  Writer<msg::BenchControl> w(a, "lunar_control_writer", &waker);
  msg::BenchControl c;
  c.command(msg::CMD_START);
  c.run_id(77);
  ASSERT_TRUE(w.write(c));
  Participant b(options("b"));
  Reader<msg::BenchControl> r(b, "lunar_control_reader", &waker);
  ASSERT_TRUE(waker.wait_for([&] { return r.received() == 1; }, 10s));
  msg::BenchControl got;
  ASSERT_TRUE(r.pop(got));
  EXPECT_EQ(got.run_id(), 77u);
  EXPECT_EQ(got.command(), msg::CMD_START);
}

TEST(DdsTest, SerializedBytesArePlainCdrWithEncapsulationHeader) {
  msg::TruthState t;
  t.vehicle("lander");
  t.header().sim_time_ns(123);
  const auto bytes = serialize(t);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);  // CDR_LE: plain (XCDR1) little endian
  const auto again = serialize(t);
  EXPECT_EQ(bytes, again);
}

TEST(DdsTest, DomainIdComesFromCliThenEnvironmentAndIsRangeChecked) {
  ::unsetenv("LUNAR_DOMAIN");
  EXPECT_EQ(resolve_domain_id(-1), 0);
  EXPECT_EQ(resolve_domain_id(12), 12);
  ::setenv("LUNAR_DOMAIN", "17", 1);
  EXPECT_EQ(resolve_domain_id(-1), 17);
  EXPECT_EQ(resolve_domain_id(3), 3);
  ::setenv("LUNAR_DOMAIN", "999", 1);
  EXPECT_THROW(resolve_domain_id(-1), ConfigError);
  ::setenv("LUNAR_DOMAIN", "abc", 1);
  EXPECT_THROW(resolve_domain_id(-1), ConfigError);
  ::unsetenv("LUNAR_DOMAIN");
  EXPECT_THROW(resolve_domain_id(233), ConfigError);
}

// The profiles are user input: bad ones are a ConfigError (exit 2), naming the file and the fault.
TEST(DdsTest, MissingProfilesFileIsAClearError) {
  ParticipantOptions o = options("x");
  o.profiles_file = "/nonexistent/profiles.xml";
  try {
    Participant p(o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "DDS profiles /nonexistent/profiles.xml: cannot read the file (--profiles or $LUNAR_DDS_PROFILES)");
  }
  const std::string not_xml = ::testing::TempDir() + "/not-profiles.xml";
  { std::ofstream(not_xml) << "this is not XML\n"; }
  o.profiles_file = not_xml;
  try {
    Participant p(o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "DDS profiles " + not_xml + ": not a Fast DDS XML profiles file");
  }
}

// The bench's CAs, certificates and signed documents, made once per test process by the real
// script (openssl).
const std::string& security_dir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/lunar_dds_test_security_" + std::to_string(::getpid());
    const std::string cmd = std::string(LUNAR_SOURCE_DIR) + "/deploy/security/make-security.sh " + d + " > /dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    static const std::string gone = d;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(gone, ec);  // its CA keys do not stay in /tmp
    });
    return d;
  }();
  return dir;
}

// GIVEN two participants with the bench's certificates (the plant, which may publish TruthState,
// and the sensor emulator, which may read it) and a third without security on the same domain
// WHEN the plant writes THEN the emulator reads every sample and the plain participant's reader
// never matches.
TEST(DdsTest, SecureParticipantsTalkAndAPlainOneIsLeftOut) {
  Waker waker;
  ParticipantOptions po = options("plant");
  po.security_dir = security_dir();
  ParticipantOptions io = options("imu");
  io.security_dir = security_dir();
  Participant plant(po);
  Participant imu(io);
  Participant stranger(options("stranger"));
  Writer<msg::TruthState> w(plant, "lunar_lockstep_writer", &waker);
  Reader<msg::TruthState> r(imu, "lunar_lockstep_reader", &waker);
  Reader<msg::TruthState> spy(stranger, "lunar_lockstep_reader", &waker);
  ASSERT_TRUE(waker.wait_for([&] { return w.matched() == 1 && r.matched() == 1; }, 20s));
  for (std::uint32_t i = 1; i <= 50; ++i) {
    msg::TruthState t;
    t.header().seq(i);
    ASSERT_TRUE(w.write(t));
  }
  ASSERT_TRUE(waker.wait_for([&] { return r.received() == 50; }, 10s));
  EXPECT_TRUE(w.wait_for_acks(5.0));
  EXPECT_EQ(w.matched(), 1);  // never the stranger's
  EXPECT_EQ(spy.matched(), 0);
  EXPECT_EQ(spy.received(), 0u);
}

// GIVEN the sensor emulator's certificate, whose permissions do not allow publishing TruthState
// WHEN it creates that writer THEN access control refuses it.
TEST(DdsTest, APermissionThatIsNotGrantedRefusesTheWriter) {
  ParticipantOptions io = options("imu");
  io.security_dir = security_dir();
  Participant imu(io);
  EXPECT_THROW(Writer<msg::TruthState>(imu, "lunar_lockstep_writer"), DdsError);
  Writer<msg::ImuSample> allowed(imu, "lunar_lockstep_writer");  // the emulator's own topic
}

// A security folder without the identity's key is refused before any participant exists,
// naming the file.
TEST(DdsTest, AMissingSecurityFileIsAClearError) {
  const std::string d = ::testing::TempDir() + "/lunar_dds_test_nokey_" + std::to_string(::getpid());
  ASSERT_EQ(
      std::system(("rm -rf " + d + " && cp -r " + security_dir() + " " + d + " && rm " + d + "/plant.key").c_str()), 0);
  ParticipantOptions o = options("plant");
  o.security_dir = d;
  try {
    Participant p(o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--secure " + d + ": " + d +
                                         "/plant.key: cannot read the file "
                                         "(deploy/security/make-security.sh " +
                                         d + " makes it)");
  }
  std::error_code ec;
  std::filesystem::remove_all(d, ec);
  const auto props = security_properties(security_dir(), "plant");
  ASSERT_EQ(props.size(), 9u);
  EXPECT_EQ(props[0], (std::pair<std::string, std::string>{"dds.sec.auth.plugin", "builtin.PKI-DH"}));
  EXPECT_EQ(props[2].second, "file://" + security_dir() + "/plant.pem");
  EXPECT_EQ(props[7].second, "file://" + security_dir() + "/permissions-plant.p7s");
  EXPECT_EQ(props[8], (std::pair<std::string, std::string>{"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}));
}

}  // namespace
}  // namespace lunar::dds
