#include "lunar/monitor/omgidl.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <idl_schemas.hpp>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "lunar/dds/endpoints.hpp"
#include "lunar/monitor/monitor_core.hpp"

namespace lunar::monitor::omgidl {
namespace {

static_assert(std::endian::native == std::endian::little, "CdrBuilder writes little-endian hosts' bytes");

/// Hand-built CDR: values at their alignment (8-byte types align to 4 in XCDR2), either byte order.
class CdrBuilder {
 public:
  CdrBuilder(bool big_endian, bool xcdr2) : big_endian_(big_endian), xcdr2_(xcdr2) {
    bytes_ = {0, static_cast<std::uint8_t>((xcdr2 ? 6 : 0) + (big_endian ? 0 : 1)), 0, 0};
  }
  template <class T>
  CdrBuilder& put(T v) {
    align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    if (big_endian_) {
      std::reverse(raw, raw + sizeof(T));
    }
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
    return *this;
  }
  CdrBuilder& str(std::string_view s) {
    put(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  /// XCDR2 only: a DHEADER placeholder, patched by end_dheader() with the size of what follows.
  std::size_t begin_dheader() {
    if (!xcdr2_) {
      return 0;
    }
    put(std::uint32_t{0});
    return bytes_.size();
  }
  void end_dheader(std::size_t at) {
    if (!xcdr2_) {
      return;
    }
    const auto size = static_cast<std::uint32_t>(bytes_.size() - at);
    for (int i = 0; i < 4; ++i) {
      const int shift = big_endian_ ? 24 - 8 * i : 8 * i;
      bytes_[at - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(size >> shift);
    }
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  void align(std::size_t n) {
    const std::size_t a = std::min<std::size_t>(n, xcdr2_ ? 4 : 8);
    while ((bytes_.size() - 4) % a != 0) {
      bytes_.push_back(0);
    }
  }

  bool big_endian_;
  bool xcdr2_;
  std::vector<std::uint8_t> bytes_;
};

Schema parsed(const std::string& text) {
  std::string error;
  std::optional<Schema> s = Schema::parse(text, &error);
  if (!s) {
    ADD_FAILURE() << "parse failed: " << error;
    return *Schema::parse("struct Empty { long x; };", nullptr);
  }
  return *s;
}

std::string parse_error(const std::string& text) {
  std::string error;
  const std::optional<Schema> s = Schema::parse(text, &error);
  EXPECT_FALSE(s.has_value()) << text;
  return error;
}

/// Column name -> decoded value.
std::map<std::string, std::string> decoded(const Schema& s, std::string_view type, std::span<const std::uint8_t> cdr) {
  std::vector<std::string> names;
  std::vector<std::string> values;
  std::string error;
  EXPECT_TRUE(s.columns(type, names, &error)) << error;
  EXPECT_TRUE(s.decode(type, cdr, values, &error)) << error;
  EXPECT_EQ(values.size(), names.size());
  std::map<std::string, std::string> out;
  for (std::size_t i = 0; i < std::min(names.size(), values.size()); ++i) {
    out[names[i]] = values[i];
  }
  return out;
}

/// The schema the monitor writes for a type of this IDL file.
std::string recorded(const char* idl_text) {
  return std::string(msg::idl::k_common) + idl_text;
}

/// Offset named by "byte N ..." at the start of a decode error (SIZE_MAX when there is none).
std::size_t error_offset(const std::string& error) {
  if (error.rfind("byte ", 0) != 0) {
    return std::numeric_limits<std::size_t>::max();
  }
  return std::strtoull(error.c_str() + 5, nullptr, 10);
}

/// Exact equality with a double written in shortest form.
void expect_double(const std::map<std::string, std::string>& v, const std::string& column, double expected) {
  ASSERT_EQ(v.count(column), 1u) << column;
  const std::string& text = v.at(column);
  char* end = nullptr;
  const double back = std::strtod(text.c_str(), &end);
  EXPECT_EQ(*end, '\0') << column << " = " << text;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(expected)) << column << " = " << text;
}

TEST(OmgIdlTest, EverySchemaTheMonitorRecordsParses) {
  struct File {
    const char* text;
    std::vector<std::string> structs;  // after SampleHeader, in order
  };
  const std::vector<File> files = {
      {msg::idl::k_clock, {"lunar::msg::SimClock"}},
      {msg::idl::k_truth, {"lunar::msg::TruthState"}},
      {msg::idl::k_sensors, {"lunar::msg::ImuSample", "lunar::msg::AltimeterSample", "lunar::msg::VelocimeterSample"}},
      {msg::idl::k_guidance, {"lunar::msg::ThrustCommand", "lunar::msg::NavState", "lunar::msg::GuidanceStatus"}},
      {msg::idl::k_bench, {"lunar::msg::TouchdownReport", "lunar::msg::BenchControl", "lunar::msg::Heartbeat"}},
      {msg::idl::k_handover, {"lunar::msg::HandoverState"}},
      {msg::idl::k_hil, {"lunar::msg::E2eCounts", "lunar::msg::CanBridgeStats"}},
  };
  for (const File& f : files) {
    const Schema s = parsed(recorded(f.text));
    std::vector<std::string> expected = {"lunar::msg::SampleHeader"};
    expected.insert(expected.end(), f.structs.begin(), f.structs.end());
    EXPECT_EQ(s.struct_names(), expected);
    for (const std::string& name : expected) {
      EXPECT_TRUE(s.has_struct(name));
      EXPECT_TRUE(s.has_struct("::" + name));
      std::vector<std::string> columns;
      std::string error;
      EXPECT_TRUE(s.columns(name, columns, &error)) << error;
      EXPECT_FALSE(columns.empty());
    }
    EXPECT_FALSE(s.has_struct("lunar::msg::Nothing"));
    EXPECT_FALSE(s.has_struct("SampleHeader"));  // only fully scoped names
  }
}

TEST(OmgIdlTest, TruthStateColumnsAreItsMembersFlattened) {
  const Schema s = parsed(recorded(msg::idl::k_truth));
  std::vector<std::string> columns;
  ASSERT_TRUE(s.columns("lunar::msg::TruthState", columns, nullptr));
  const std::vector<std::string> expected = {"vehicle",
                                             "header.sim_time_ns",
                                             "header.seq",
                                             "header.source",
                                             "r_I_m[0]",
                                             "r_I_m[1]",
                                             "r_I_m[2]",
                                             "v_I_mps[0]",
                                             "v_I_mps[1]",
                                             "v_I_mps[2]",
                                             "q_IB[0]",
                                             "q_IB[1]",
                                             "q_IB[2]",
                                             "q_IB[3]",
                                             "omega_B_radps[0]",
                                             "omega_B_radps[1]",
                                             "omega_B_radps[2]",
                                             "mass_kg",
                                             "propellant_kg",
                                             "thrust_N",
                                             "altitude_m",
                                             "v_rel_I_mps[0]",
                                             "v_rel_I_mps[1]",
                                             "v_rel_I_mps[2]",
                                             "interval_start_ns",
                                             "dv_B_mps[0]",
                                             "dv_B_mps[1]",
                                             "dv_B_mps[2]",
                                             "dtheta_B_rad[0]",
                                             "dtheta_B_rad[1]",
                                             "dtheta_B_rad[2]",
                                             "engine_on",
                                             "contact"};
  EXPECT_EQ(columns, expected);
  std::string error;
  EXPECT_FALSE(s.columns("lunar::msg::NavState", columns, &error));
  EXPECT_EQ(error, "unknown struct 'lunar::msg::NavState'");
}

TEST(OmgIdlTest, TruthStateFromFastCdrDecodesToEveryValue) {
  msg::TruthState t;
  t.vehicle("lander-1");
  t.header().sim_time_ns(-1234567890123);
  t.header().seq(4000000000u);
  t.header().source("plant");
  t.r_I_m({1737400.5, -2.25, 3e-7});
  t.v_I_mps({0.1, 1.0 / 3.0, -1e300});
  t.q_IB({1.0, 0.0, -0.0, 0.5});
  t.omega_B_radps({1e-9, 2.5e-9, 3.5});
  t.mass_kg(15103.25);
  t.propellant_kg(8000.125);
  t.thrust_N(45000.0);
  t.altitude_m(15240.75);
  t.v_rel_I_mps({-1.5, 1680.25, 0.03125});
  t.interval_start_ns(std::numeric_limits<std::int64_t>::min());
  t.dv_B_mps({0.016, -0.0005, 1e-12});
  t.dtheta_B_rad({-1e-6, 2e-6, 5e-324});
  t.engine_on(true);
  t.contact(false);
  const std::vector<std::uint8_t> bytes = dds::serialize(t);
  ASSERT_FALSE(bytes.empty());
  const auto v = decoded(parsed(recorded(msg::idl::k_truth)), "lunar::msg::TruthState", bytes);
  const std::map<std::string, std::string> expected = {
      {"vehicle", "lander-1"},
      {"header.sim_time_ns", "-1234567890123"},
      {"header.seq", "4000000000"},
      {"header.source", "plant"},
      {"r_I_m[0]", "1737400.5"},
      {"r_I_m[1]", "-2.25"},
      {"r_I_m[2]", "3e-07"},
      {"v_I_mps[0]", "0.1"},
      {"v_I_mps[1]", "0.3333333333333333"},
      {"v_I_mps[2]", "-1e+300"},
      {"q_IB[0]", "1"},
      {"q_IB[1]", "0"},
      {"q_IB[2]", "-0"},
      {"q_IB[3]", "0.5"},
      {"omega_B_radps[0]", "1e-09"},
      {"omega_B_radps[1]", "2.5e-09"},
      {"omega_B_radps[2]", "3.5"},
      {"mass_kg", "15103.25"},
      {"propellant_kg", "8000.125"},
      {"thrust_N", "45000"},
      {"altitude_m", "15240.75"},
      {"v_rel_I_mps[0]", "-1.5"},
      {"v_rel_I_mps[1]", "1680.25"},
      {"v_rel_I_mps[2]", "0.03125"},
      {"interval_start_ns", "-9223372036854775808"},
      {"dv_B_mps[0]", "0.016"},
      {"dv_B_mps[1]", "-5e-04"},  // shortest: one character fewer than -0.0005
      {"dv_B_mps[2]", "1e-12"},
      {"dtheta_B_rad[0]", "-1e-06"},
      {"dtheta_B_rad[1]", "2e-06"},
      {"dtheta_B_rad[2]", "5e-324"},
      {"engine_on", "true"},
      {"contact", "false"}};
  EXPECT_EQ(v, expected);
}

// GIVEN real TruthState and ImuSample samples from Fast CDR WHEN the monitor checks them for NaN and
// infinity THEN a finite one passes (a string "inf" and integer members are not floating), and the
// first non-finite float or double member is named with its value; an unknown type is refused; a
// truncated sample is said not to decode (not counted as non-finite).
TEST(OmgIdlTest, NonFiniteCheckNamesTheFirstNaNOrInfinity) {
  const Schema truth = parsed(recorded(msg::idl::k_truth));
  std::vector<std::size_t> floating;
  std::vector<std::string> columns;
  ASSERT_TRUE(truth.floating_columns("lunar::msg::TruthState", floating, nullptr));
  ASSERT_TRUE(truth.columns("lunar::msg::TruthState", columns, nullptr));
  std::set<std::string> names;
  for (const std::size_t c : floating) {
    names.insert(columns.at(c));
  }
  for (const char* f : {"r_I_m[0]", "r_I_m[2]", "q_IB[3]", "mass_kg", "dtheta_B_rad[2]"}) {
    EXPECT_EQ(names.count(f), 1u) << f;
  }
  for (const char* f : {"vehicle", "header.seq", "header.sim_time_ns", "interval_start_ns", "engine_on"}) {
    EXPECT_EQ(names.count(f), 0u) << f;
  }

  using R = NonFiniteCheck::Result;
  NonFiniteCheck check(truth, "lunar::msg::TruthState");
  std::string what = "untouched";
  msg::TruthState t;
  t.vehicle("inf");
  t.r_I_m({1737400.0, 2.0, 3.0});
  t.interval_start_ns(std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(check.check(dds::serialize(t), &what), R::kFinite);
  EXPECT_EQ(what, "untouched");
  t.v_I_mps({0.0, std::numeric_limits<double>::quiet_NaN(), 0.0});
  EXPECT_EQ(check.check(dds::serialize(t), &what), R::kNonFinite);
  EXPECT_EQ(what, "v_I_mps[1] = nan");
  t.r_I_m({1737400.0, 2.0, -std::numeric_limits<double>::infinity()});
  EXPECT_EQ(check.check(dds::serialize(t), &what), R::kNonFinite);
  EXPECT_EQ(what, "r_I_m[2] = -inf");  // the first in member order
  std::vector<std::uint8_t> cut = dds::serialize(t);
  cut.resize(cut.size() / 2);
  EXPECT_EQ(check.check(cut, &what), R::kUndecodable);  // not checked, and not taken for a NaN
  EXPECT_EQ(what.rfind("byte ", 0), 0u) << what;

  NonFiniteCheck imu(parsed(recorded(msg::idl::k_sensors)), "lunar::msg::ImuSample");
  msg::ImuSample s;
  EXPECT_EQ(imu.check(dds::serialize(s), nullptr), R::kFinite);
  s.dtheta_B_rad({0.0, 0.0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(imu.check(dds::serialize(s), &what), R::kNonFinite);
  EXPECT_EQ(what, "dtheta_B_rad[2] = inf");
  EXPECT_THROW(NonFiniteCheck(truth, "lunar::msg::Nope"), std::invalid_argument);
}

TEST(OmgIdlTest, NavStateFromFastCdrDecodesToEveryValue) {
  msg::NavState n;
  n.header().sim_time_ns(42);
  n.header().seq(7);
  n.header().source("guidance");
  n.r_I_m({1.0e6, -2.0e6, 3.0e6 + 0.125});
  n.v_I_mps({-1600.5, 12.75, -0.001});
  n.q_IB({0.7071067811865476, 0.0, 0.7071067811865475, -1e-17});
  n.mass_kg(14999.0);
  n.altitude_m(-0.5);
  std::array<double, 36> cov{};
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (double& c : cov) {
    c = u(rng);
  }
  n.cov_rv(cov);
  n.initialised(true);
  const auto v = decoded(parsed(recorded(msg::idl::k_guidance)), "lunar::msg::NavState", dds::serialize(n));
  EXPECT_EQ(v.size(), 3u + 3 + 3 + 4 + 2 + 36 + 1);
  EXPECT_EQ(v.at("header.source"), "guidance");
  EXPECT_EQ(v.at("header.sim_time_ns"), "42");
  for (int i = 0; i < 3; ++i) {
    expect_double(v, "r_I_m[" + std::to_string(i) + "]", n.r_I_m()[static_cast<std::size_t>(i)]);
    expect_double(v, "v_I_mps[" + std::to_string(i) + "]", n.v_I_mps()[static_cast<std::size_t>(i)]);
  }
  for (int i = 0; i < 4; ++i) {
    expect_double(v, "q_IB[" + std::to_string(i) + "]", n.q_IB()[static_cast<std::size_t>(i)]);
  }
  for (std::size_t i = 0; i < 36; ++i) {
    expect_double(v, "cov_rv[" + std::to_string(i) + "]", cov[i]);
  }
  EXPECT_EQ(v.at("mass_kg"), "14999");
  EXPECT_EQ(v.at("altitude_m"), "-0.5");
  EXPECT_EQ(v.at("initialised"), "true");
}

TEST(OmgIdlTest, EnumsStringsAndNestedStructsFromFastCdr) {
  {
    msg::ThrustCommand c;
    c.header().source("guidance");
    c.engine_on(true);
    c.mode(msg::THRUST_NEWTONS);
    c.throttle(0.75);
    c.thrust_N(30000.5);
    c.u_thrust_I({0.6, -0.8, 0.0});
    const auto v = decoded(parsed(recorded(msg::idl::k_guidance)), "lunar::msg::ThrustCommand", dds::serialize(c));
    EXPECT_EQ(v.at("mode"), "THRUST_NEWTONS");
    EXPECT_EQ(v.at("engine_on"), "true");
    EXPECT_EQ(v.at("throttle"), "0.75");
    EXPECT_EQ(v.at("thrust_N"), "30000.5");
    EXPECT_EQ(v.at("u_thrust_I[1]"), "-0.8");
  }
  {
    msg::GuidanceStatus g;
    g.phase(msg::PHASE_TERMINAL);
    g.safe_mode(true);
    g.imu_gaps(4294967295u);
    g.velocimeter_updates(12);
    g.message("gate, \"terminal\"\nnext: touchdown");
    const auto v = decoded(parsed(recorded(msg::idl::k_guidance)), "lunar::msg::GuidanceStatus", dds::serialize(g));
    EXPECT_EQ(v.at("phase"), "PHASE_TERMINAL");
    EXPECT_EQ(v.at("armed"), "false");
    EXPECT_EQ(v.at("safe_mode"), "true");
    EXPECT_EQ(v.at("imu_gaps"), "4294967295");
    EXPECT_EQ(v.at("velocimeter_updates"), "12");
    EXPECT_EQ(v.at("message"), "gate, \"terminal\"\nnext: touchdown");
    EXPECT_EQ(csv_field(v.at("message")), "\"gate, \"\"terminal\"\"\nnext: touchdown\"");
  }
  {
    msg::Heartbeat h;
    h.process("can-bridge");
    h.header().seq(99);
    h.state(msg::PROC_RUNNING);
    h.pid(31337);
    h.wall_time_ns(1718000000123456789);
    h.steps(std::numeric_limits<std::uint64_t>::max());
    h.info("");
    const auto v = decoded(parsed(recorded(msg::idl::k_bench)), "lunar::msg::Heartbeat", dds::serialize(h));
    EXPECT_EQ(v.at("process"), "can-bridge");
    EXPECT_EQ(v.at("header.seq"), "99");
    EXPECT_EQ(v.at("header.source"), "");
    EXPECT_EQ(v.at("state"), "PROC_RUNNING");
    EXPECT_EQ(v.at("pid"), "31337");
    EXPECT_EQ(v.at("wall_time_ns"), "1718000000123456789");
    EXPECT_EQ(v.at("steps"), "18446744073709551615");
    EXPECT_EQ(v.at("info"), "");
  }
  {
    msg::CanBridgeStats c;
    c.can_interface("vcan0");
    c.heartbeat_age_ms(-1);
    c.e2e().ok(1000001);
    c.e2e().unknown_ids(3);
    c.bus_load(0.4375);
    c.bus_off_events(2);
    const auto v = decoded(parsed(recorded(msg::idl::k_hil)), "lunar::msg::CanBridgeStats", dds::serialize(c));
    EXPECT_EQ(v.at("can_interface"), "vcan0");
    EXPECT_EQ(v.at("heartbeat_age_ms"), "-1");
    EXPECT_EQ(v.at("e2e.ok"), "1000001");
    EXPECT_EQ(v.at("e2e.lost"), "0");
    EXPECT_EQ(v.at("e2e.unknown_ids"), "3");
    EXPECT_EQ(v.at("bus_load"), "0.4375");
    EXPECT_EQ(v.at("bus_off_events"), "2");
  }
  {
    msg::SimClock k;
    k.step(123456789012);
    k.bus_step_ns(10'000'000);
    k.state(msg::RUN_FINISHED);
    k.lockstep(true);
    const auto v = decoded(parsed(recorded(msg::idl::k_clock)), "lunar::msg::SimClock", dds::serialize(k));
    EXPECT_EQ(v.at("step"), "123456789012");
    EXPECT_EQ(v.at("bus_step_ns"), "10000000");
    EXPECT_EQ(v.at("state"), "RUN_FINISHED");
    EXPECT_EQ(v.at("lockstep"), "true");
  }
}

template <class T>
void expect_default_decodes(const char* idl_text) {
  const Schema s = parsed(recorded(idl_text));
  std::vector<std::string> names;
  std::vector<std::string> values;
  std::string error;
  const char* type = dds::TopicTraits<T>::kTypeName;
  ASSERT_TRUE(s.columns(type, names, &error)) << error;
  EXPECT_TRUE(s.decode(type, dds::serialize(T{}), values, &error)) << type << ": " << error;
  EXPECT_EQ(values.size(), names.size()) << type;
}

TEST(OmgIdlTest, EveryRecordedTypeDecodesFromFastCdr) {
  expect_default_decodes<msg::SimClock>(msg::idl::k_clock);
  expect_default_decodes<msg::TruthState>(msg::idl::k_truth);
  expect_default_decodes<msg::ImuSample>(msg::idl::k_sensors);
  expect_default_decodes<msg::AltimeterSample>(msg::idl::k_sensors);
  expect_default_decodes<msg::VelocimeterSample>(msg::idl::k_sensors);
  expect_default_decodes<msg::ThrustCommand>(msg::idl::k_guidance);
  expect_default_decodes<msg::NavState>(msg::idl::k_guidance);
  expect_default_decodes<msg::GuidanceStatus>(msg::idl::k_guidance);
  expect_default_decodes<msg::TouchdownReport>(msg::idl::k_bench);
  expect_default_decodes<msg::BenchControl>(msg::idl::k_bench);
  expect_default_decodes<msg::Heartbeat>(msg::idl::k_bench);
  expect_default_decodes<msg::HandoverState>(msg::idl::k_handover);
  expect_default_decodes<msg::CanBridgeStats>(msg::idl::k_hil);
}

// ---- hand-built CDR ----

constexpr const char* kAllIdl = R"idl(
/* Every construct the decoder supports, in one struct. */
module t {
  /// A size, and one computed from it.
  const long N = 2;
  const unsigned long M = N + 1;  // 3
  const string NAME = "not; a size";
  typedef double Vec2[N];
  enum Color { RED, GREEN, @value(7) BLUE };
  module inner {
    @final struct Point { short x; long y; };
  };
  @final
  struct All {
    @key octet o;
    Vec2 v;
    long m[N][M];
    sequence<unsigned short> s;
    sequence<inner::Point, 4> pts;
    Color c, c2;
    string<8> name;
    long long big;
    @id(20) boolean b;
    char ch;
    int8 i8;
    float f;
    ::t::inner::Point p;
  };
};
)idl";

std::vector<std::uint8_t> all_message(bool big_endian, bool xcdr2, std::uint32_t points = 2) {
  CdrBuilder b(big_endian, xcdr2);
  b.put(std::uint8_t{200}).put(1.5).put(-0.25);
  for (const std::int32_t x : {1, 2, 3, 4, 5, -6}) {
    b.put(x);
  }
  b.put(std::uint32_t{3}).put(std::uint16_t{10}).put(std::uint16_t{20}).put(std::uint16_t{65535});
  const std::size_t dh = b.begin_dheader();
  b.put(points);
  for (std::uint32_t i = 0; i < points; ++i) {
    b.put(static_cast<std::int16_t>(i == 0 ? -1 : 2)).put(static_cast<std::int32_t>(i == 0 ? 100000 : -3));
  }
  b.end_dheader(dh);
  b.put(std::uint32_t{7}).put(std::uint32_t{5}).str("hi").put(std::int64_t{-9'000'000'000'000'000'000});
  b.put(std::uint8_t{1}).put('Z').put(std::int8_t{-5}).put(0.1F).put(std::int16_t{7}).put(std::int32_t{8});
  return b.bytes();
}

const std::vector<std::string> kAllColumns = {"o",       "v[0]",    "v[1]", "m[0][0]", "m[0][1]", "m[0][2]", "m[1][0]",
                                              "m[1][1]", "m[1][2]", "s",    "pts",     "c",       "c2",      "name",
                                              "big",     "b",       "ch",   "i8",      "f",       "p.x",     "p.y"};
const std::vector<std::string> kAllValues = {"200",
                                             "1.5",
                                             "-0.25",
                                             "1",
                                             "2",
                                             "3",
                                             "4",
                                             "5",
                                             "-6",
                                             "[10 20 65535]",
                                             "[{-1 100000} {2 -3}]",
                                             "BLUE",
                                             "5",
                                             "hi",
                                             "-9000000000000000000",
                                             "true",
                                             "Z",
                                             "-5",
                                             "0.1",
                                             "7",
                                             "8"};

TEST(OmgIdlTest, TypedefMultiDimArraySequencesEnumConstsInEveryEncoding) {
  const Schema s = parsed(kAllIdl);
  std::vector<std::string> columns;
  ASSERT_TRUE(s.columns("t::All", columns, nullptr));
  EXPECT_EQ(columns, kAllColumns);
  std::vector<std::string> values;
  std::string error;
  for (const bool big_endian : {false, true}) {
    for (const bool xcdr2 : {false, true}) {
      const std::vector<std::uint8_t> bytes = all_message(big_endian, xcdr2);
      EXPECT_TRUE(s.decode("t::All", bytes, values, &error)) << big_endian << xcdr2 << ": " << error;
      EXPECT_EQ(values, kAllValues) << "big endian " << big_endian << ", xcdr2 " << xcdr2;
    }
  }
  // A cut message names the column it stopped in, however deep.
  const std::vector<std::uint8_t> bytes = all_message(false, false);
  EXPECT_FALSE(s.decode("t::All", std::span(bytes).first(36), values, &error));
  EXPECT_EQ(error, "byte 36 (m[0][2]): 4-byte int32 runs past the message's end (36 bytes)");
  EXPECT_FALSE(s.decode("t::All", std::span(bytes).first(bytes.size() - 1), values, &error));
  EXPECT_EQ(error, "byte " + std::to_string(bytes.size() - 4) + " (p.y): 4-byte int32 runs past the message's end (" +
                       std::to_string(bytes.size() - 1) + " bytes)");
  // The two encodings differ where 8-byte values align: read as the other, the message is not the same.
  std::vector<std::uint8_t> wrong = all_message(false, false);
  wrong[1] = 0x07;
  if (s.decode("t::All", wrong, values, &error)) {
    EXPECT_NE(values, kAllValues);
  }
}

TEST(OmgIdlTest, AlignmentIsEightInXcdr1AndFourInXcdr2) {
  const Schema s = parsed("struct A { octet a; double d; };");
  std::vector<std::string> values;
  std::string error;
  const std::vector<std::uint8_t> le1 = {0, 1, 0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x04, 0x40};
  const std::vector<std::uint8_t> be1 = {0, 0, 0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0x40, 0x04, 0, 0, 0, 0, 0, 0};
  const std::vector<std::uint8_t> le2 = {0, 7, 0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x04, 0x40};
  const std::vector<std::uint8_t> be2 = {0, 6, 0, 0, 9, 0, 0, 0, 0x40, 0x04, 0, 0, 0, 0, 0, 0};
  for (const auto* bytes : {&le1, &be1, &le2, &be2}) {
    ASSERT_TRUE(s.decode("A", *bytes, values, &error)) << error;
    EXPECT_EQ(values, (std::vector<std::string>{"9", "2.5"}));
  }
  // XCDR1 bytes cut to XCDR2's length: the double runs past the end.
  EXPECT_FALSE(s.decode("A", std::span(le1).first(16), values, &error));
  EXPECT_EQ(error, "byte 12 (d): 8-byte double runs past the message's end (16 bytes)");
}

TEST(OmgIdlTest, SequenceOfStringsAndArraysInXcdr2CarryDheaders) {
  const Schema s = parsed(
      "typedef double V[2]; struct S { sequence<string> names; sequence<V> vs; string tags[2]; sequence<long> n; };");
  for (const bool xcdr2 : {false, true}) {
    CdrBuilder b(false, xcdr2);
    std::size_t dh = b.begin_dheader();
    b.put(std::uint32_t{2}).str("a,b").str("");
    b.end_dheader(dh);
    dh = b.begin_dheader();
    b.put(std::uint32_t{1});
    b.put(0.5).put(-4.0);
    b.end_dheader(dh);
    dh = b.begin_dheader();
    b.str("x").str("y");
    b.end_dheader(dh);
    b.put(std::uint32_t{0});
    std::vector<std::string> values;
    std::string error;
    ASSERT_TRUE(s.decode("S", b.bytes(), values, &error)) << error;
    EXPECT_EQ(values, (std::vector<std::string>{"[a,b ]", "[[0.5 -4]]", "x", "y", "[]"})) << xcdr2;
  }
}

// ---- malformed messages ----

TEST(OmgIdlTest, EveryTruncationOfARealMessageIsAnErrorBeforeItsEnd) {
  msg::GuidanceStatus g;
  g.header().source("guidance");
  g.message("braking");
  msg::Heartbeat h;
  h.process("plant");
  h.info("waiting for imu");
  msg::CanBridgeStats c;
  c.can_interface("vcan1");
  const std::vector<std::pair<std::string, std::vector<std::uint8_t>>> messages = {
      {"lunar::msg::TruthState", dds::serialize(msg::TruthState{})},
      {"lunar::msg::GuidanceStatus", dds::serialize(g)},
      {"lunar::msg::Heartbeat", dds::serialize(h)},
      {"lunar::msg::CanBridgeStats", dds::serialize(c)}};
  const std::vector<const char*> idl = {msg::idl::k_truth, msg::idl::k_guidance, msg::idl::k_bench, msg::idl::k_hil};
  std::vector<std::string> values;
  for (std::size_t k = 0; k < messages.size(); ++k) {
    const Schema s = parsed(recorded(idl[k]));
    const auto& [type, bytes] = messages[k];
    std::string error;
    ASSERT_TRUE(s.decode(type, bytes, values, &error)) << error;
    std::vector<std::string> columns;
    ASSERT_TRUE(s.columns(type, columns, &error)) << error;
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
      error.clear();
      ASSERT_FALSE(s.decode(type, cut, values, &error)) << type << " cut at " << n;
      // The offset is where the first missing value begins: at most the cut, before the real end.
      EXPECT_LE(error_offset(error), n) << type << " cut at " << n << ": " << error;
      EXPECT_LT(error_offset(error), bytes.size()) << type << " cut at " << n << ": " << error;
      if (n >= 4) {  // then the error names the column being read
        const std::size_t open = error.find(" (");
        const std::size_t close = error.find("): ");
        ASSERT_TRUE(open != std::string::npos && close != std::string::npos) << error;
        const std::string column = error.substr(open + 2, close - open - 2);
        EXPECT_NE(std::find(columns.begin(), columns.end(), column), columns.end()) << error;
      }
    }
  }
}

TEST(OmgIdlTest, StringLengthOfAllOnesIsAnError) {
  msg::Heartbeat h;
  h.process("plant");
  std::vector<std::uint8_t> bytes = dds::serialize(h);
  std::fill(bytes.begin() + 4, bytes.begin() + 8, 0xFF);  // process is the first member
  std::vector<std::string> values;
  std::string error;
  EXPECT_FALSE(parsed(recorded(msg::idl::k_bench)).decode("lunar::msg::Heartbeat", bytes, values, &error));
  EXPECT_EQ(error, "byte 4 (process): string length 4294967295 runs past the message's end (" +
                       std::to_string(bytes.size()) + " bytes)");
}

TEST(OmgIdlTest, SequenceLengthBeyondTheMessageIsAnErrorWithoutAllocating) {
  const Schema s = parsed("struct S { long a; sequence<double> d; sequence<octet, 3> small; };");
  CdrBuilder b(false, false);
  b.put(std::int32_t{1}).put(std::uint32_t{1U << 31}).put(1.0);
  std::vector<std::string> values;
  std::string error;
  EXPECT_FALSE(s.decode("S", b.bytes(), values, &error));
  EXPECT_EQ(error, "byte 8 (d): sequence length 2147483648 runs past the message's end (20 bytes)");
  // 2 doubles claimed, 1 present: also caught before reading.
  CdrBuilder c(false, false);
  c.put(std::int32_t{1}).put(std::uint32_t{2}).put(1.0);
  EXPECT_FALSE(s.decode("S", c.bytes(), values, &error));
  EXPECT_EQ(error, "byte 8 (d): sequence length 2 runs past the message's end (20 bytes)");
  CdrBuilder d(false, false);
  d.put(std::int32_t{1}).put(std::uint32_t{0}).put(std::uint32_t{4});
  d.put(std::uint32_t{0});
  EXPECT_FALSE(s.decode("S", d.bytes(), values, &error));
  EXPECT_EQ(error, "byte 12 (small): sequence length 4 exceeds its bound of 3");
}

TEST(OmgIdlTest, BooleanOtherThanZeroOrOneIsAnError) {
  std::vector<std::uint8_t> bytes = dds::serialize(msg::TruthState{});
  const std::size_t at = bytes.size() - 2;  // engine_on, then contact
  bytes[at] = 2;
  std::vector<std::string> values;
  std::string error;
  EXPECT_FALSE(parsed(recorded(msg::idl::k_truth)).decode("lunar::msg::TruthState", bytes, values, &error));
  EXPECT_EQ(error, "byte " + std::to_string(at) + " (engine_on): boolean 2 is neither 0 nor 1");
}

TEST(OmgIdlTest, BoundedStringTooLongOrWithoutTerminatorIsAnError) {
  const Schema s = parsed(msg::idl::k_common);
  std::vector<std::string> values;
  std::string error;
  CdrBuilder b(false, false);
  b.put(std::int64_t{1}).put(std::uint32_t{2}).str(std::string(33, 'x'));
  EXPECT_FALSE(s.decode("lunar::msg::SampleHeader", b.bytes(), values, &error));
  EXPECT_EQ(error, "byte 16 (source): string of 33 characters exceeds its bound of 32");
  CdrBuilder c(false, false);
  c.put(std::int64_t{1}).put(std::uint32_t{2}).str("abc");
  std::vector<std::uint8_t> bytes = c.bytes();
  ASSERT_TRUE(s.decode("lunar::msg::SampleHeader", bytes, values, &error)) << error;
  EXPECT_EQ(values, (std::vector<std::string>{"1", "2", "abc"}));
  bytes.back() = 'd';
  EXPECT_FALSE(s.decode("lunar::msg::SampleHeader", bytes, values, &error));
  EXPECT_EQ(error, "byte 16 (source): string of length 4 has no NUL terminator");
}

TEST(OmgIdlTest, UnsupportedEncapsulationsAndExtensibilitiesAreRefused) {
  const Schema s = parsed(
      "@mutable struct M { long a; }; @appendable struct P { long a; }; struct W { M m; };"
      "struct F { long a; };");
  std::vector<std::string> values;
  std::vector<std::string> columns;
  std::string error;
  const std::vector<std::uint8_t> le = {0, 1, 0, 0, 1, 0, 0, 0};
  EXPECT_TRUE(s.columns("M", columns, &error));
  EXPECT_FALSE(s.decode("M", le, values, &error));
  EXPECT_EQ(error, "M cannot be decoded: @mutable struct M: only @final structs are decoded");
  EXPECT_FALSE(s.decode("P", le, values, &error));
  EXPECT_EQ(error, "P cannot be decoded: @appendable struct P: only @final structs are decoded");
  EXPECT_FALSE(s.decode("W", le, values, &error));
  EXPECT_EQ(error, "W cannot be decoded: member m: @mutable struct M: only @final structs are decoded");
  EXPECT_TRUE(s.decode("F", le, values, &error)) << error;
  EXPECT_EQ(values, std::vector<std::string>{"1"});
  const std::vector<std::uint8_t> pl = {0, 3, 0, 0, 1, 0, 0, 0};
  EXPECT_FALSE(s.decode("F", pl, values, &error));
  EXPECT_EQ(error.rfind("byte 0: encapsulation 0x0003 (PL_CDR_LE) is not supported", 0), 0u) << error;
  EXPECT_FALSE(s.decode("F", std::span(le).first(3), values, &error));
  EXPECT_EQ(error, "byte 0: a message of 3 bytes is shorter than its 4-byte encapsulation header");
  EXPECT_FALSE(s.decode("G", le, values, &error));
  EXPECT_EQ(error, "unknown struct 'G'");
}

TEST(OmgIdlTest, RandomlyCorruptedMessagesNeverCrash) {
  const Schema s = parsed(kAllIdl);
  const std::vector<std::uint8_t> good = all_message(false, false);
  std::mt19937 rng(7);
  std::vector<std::string> values;
  std::string error;
  int failures = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<std::uint8_t> bytes = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) {
      bytes[4 + rng() % (bytes.size() - 4)] = static_cast<std::uint8_t>(rng());
    }
    bytes[1] = static_cast<std::uint8_t>(rng() % 2 == 0 ? 1 : 7);
    if (!s.decode("t::All", bytes, values, &error)) {
      ++failures;
      EXPECT_LE(error_offset(error), bytes.size()) << error;
    }
  }
  EXPECT_GT(failures, 0);
}

// ---- malformed schemas ----

TEST(OmgIdlTest, ParseErrorsNameLineAndColumn) {
  EXPECT_EQ(parse_error("module m {\n  struct S {\n    double r_I_m[3]\n    double v;\n  };\n};\n"),
            "line 3, column 20: expected ';' after member r_I_m, found 'double'");
  EXPECT_EQ(parse_error("struct S { Foo x; };"), "line 1, column 12: unknown type 'Foo'");
  EXPECT_EQ(parse_error("struct S { long x; };\n  /* never closed\n"), "line 2, column 3: comment '/*' never closed");
  EXPECT_EQ(parse_error("module m {\n  struct S { long x; };\n"),
            "line 2, column 24: expected '}' closing module m, found the end of the text");
  EXPECT_EQ(parse_error("module m { struct S { long x; } };"),
            "line 1, column 32: expected ';' after struct m::S, found '}'");
  EXPECT_EQ(parse_error("struct S { long struct; };"), "line 1, column 16: expected a member name, found 'struct'");
  EXPECT_EQ(parse_error("union U switch (long) { case 1: long a; };"),
            "line 1, column 1: union definitions are not supported");
  EXPECT_EQ(parse_error("struct S { wstring w; };"), "line 1, column 12: type 'wstring' is not supported");
  EXPECT_EQ(parse_error("const long N = 1 << 70;"), "line 1, column 21: shift count 70 is not in [0, 63]");
  EXPECT_EQ(parse_error("const octet N = 256;"), "line 1, column 17: const N = 256 does not fit its type (octet)");
  EXPECT_EQ(parse_error("struct S { double x[0]; };"), "line 1, column 21: array size 0 is not in [1, 1000000]");
  EXPECT_EQ(parse_error("struct S { double x[N]; };"), "line 1, column 21: unknown constant 'N'");
  EXPECT_EQ(parse_error("struct S { long a; long a; };"), "line 1, column 25: duplicate member 'a' in struct S");
  EXPECT_EQ(parse_error("struct S { long a; };\nstruct S { long b; };"), "line 2, column 8: redefinition of 'S'");
  EXPECT_EQ(parse_error("struct S { };"), "line 1, column 8: struct S has no members");
  EXPECT_EQ(parse_error("struct S { long a; } ;\n$"), "line 2, column 1: unexpected character '$'");
}

TEST(OmgIdlTest, RecursiveTypesAreParseErrors) {
  EXPECT_EQ(parse_error("struct A { long x; A a; };"), "line 1, column 20: struct A contains itself");
  EXPECT_EQ(parse_error("module m { struct A { sequence<A> kids; }; };"),
            "line 1, column 32: struct m::A contains itself");
  EXPECT_EQ(parse_error("struct B; struct A { B b; }; struct B { A a; };"),
            "line 1, column 22: struct B is used before its definition (recursive types are not supported)");
}

TEST(OmgIdlTest, HostileSchemasAreRefused) {
  EXPECT_EQ(parse_error("struct S { double x[1000][1001]; };"),
            "line 1, column 19: array x has more than 1000000 elements");
  EXPECT_EQ(parse_error("struct P { double a[1000]; };\nstruct Q { P p[1000]; long one_more; };"),
            "line 2, column 8: struct Q has more than 1000000 columns (array elements counted one by one)");
  std::string nested = "struct S0 { long x; };\n";
  for (int i = 1; i < 100; ++i) {
    nested += "struct S" + std::to_string(i) + " { S" + std::to_string(i - 1) + " a; };\n";
  }
  EXPECT_EQ(parse_error(nested), "line 65, column 8: struct S64 nests types deeper than 64 levels");
  std::string sequences = "struct S { ";
  for (int i = 0; i < 10000; ++i) {
    sequences += "sequence<";
  }
  sequences += "long";
  for (int i = 0; i < 10000; ++i) {
    sequences += ">";
  }
  sequences += " x; };";
  EXPECT_NE(parse_error(sequences).find("types nested deeper than 64 levels"), std::string::npos);
  EXPECT_NE(parse_error("const long N = " + std::string(100000, '(') + "1;").find("nested too deeply"),
            std::string::npos);
  EXPECT_NE(parse_error("const long N = " + std::string(100000, '-') + "1;").find("nested too deeply"),
            std::string::npos);
  // Structs of a million columns each, unrolled: the schema as a whole has a bound too.
  std::string wide = "struct P { long a; double b; };\nstruct Q { P p[500000]; };\n";
  for (int i = 0; i < 5; ++i) {
    wide += "struct R" + std::to_string(i) + " { Q q; };\n";
  }
  EXPECT_NE(parse_error(wide).find("flatten to more than 4000000 layout entries"), std::string::npos);
}

TEST(OmgIdlTest, EveryPrefixOfASchemaParsesOrFailsCleanly) {
  const std::string text = kAllIdl;
  for (std::size_t n = 0; n <= text.size(); ++n) {
    std::string error;
    const std::optional<Schema> s = Schema::parse(text.substr(0, n), &error);
    if (!s) {
      EXPECT_EQ(error.rfind("line ", 0), 0u) << n << ": " << error;
    }
  }
}

TEST(OmgIdlTest, ScopedNamesResolveFromTheInnermostModuleOutward) {
  const Schema s = parsed(R"idl(
    struct X { long outer; };
    module a {
      struct X { double in_a; };
      module b {
        struct Y { X x; ::X gx; a::X ax; };
      };
    };
  )idl");
  std::vector<std::string> columns;
  ASSERT_TRUE(s.columns("::a::b::Y", columns, nullptr));
  EXPECT_EQ(columns, (std::vector<std::string>{"x.in_a", "gx.outer", "ax.in_a"}));
}

TEST(OmgIdlTest, ValuesReuseTheirStringsAcrossMessages) {
  const Schema s = parsed(kAllIdl);
  std::vector<std::string> values(40, std::string(100, 'q'));
  const std::vector<std::uint8_t> bytes = all_message(false, false);
  std::string error;
  ASSERT_TRUE(s.decode("t::All", bytes, values, &error)) << error;
  EXPECT_EQ(values, kAllValues);
  const char* name_storage = values[13].data();
  ASSERT_TRUE(s.decode("t::All", bytes, values, &error)) << error;
  EXPECT_EQ(values[13].data(), name_storage);
  EXPECT_EQ(values, kAllValues);
}

TEST(OmgIdlTest, CsvFieldQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("plant"), "plant");
  EXPECT_EQ(csv_field(" spaced out "), " spaced out ");
  EXPECT_EQ(csv_field("[1 2 3]"), "[1 2 3]");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("\""), "\"\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
}

}  // namespace
}  // namespace lunar::monitor::omgidl
