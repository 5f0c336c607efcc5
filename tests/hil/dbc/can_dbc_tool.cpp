// The C++ side of the DBC agreement test (dbc_agreement_test.sh):
//   can_dbc_tool frames [--fd] OUT.json  frames the codec encoded, with the codec's physical value
//                                     of every signal, for the third-party parser to decode
//   can_dbc_tool check [--fd] DBC.json   the parser's reading of hil/dbc/lunar_hil.dbc compared
//                                     with the codec's tables field by field; exit 1 on any difference
//   can_dbc_tool seeds DIR            the fuzzer's seed corpus (valid frames of every message)
// --fd: the CAN FD variant (hil/dbc/lunar_hil_fd.dbc, WireFormat::kFd in e2e.hpp).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "../message_fields.hpp"
#include "lunar/hil/e2e.hpp"
#include "lunar/hil/messages.hpp"
#include "lunar/hil/signals.hpp"

namespace lunar::hil {
namespace {

using nlohmann::json;

std::string hex(const CanFrame& f) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < f.len; ++i) {
    s += digits[f.data[i] >> 4];
    s += digits[f.data[i] & 0xF];
  }
  return s;
}

/// The codec's physical value of every signal the frame carries: the decoded struct's fields,
/// and the E2E header and spare nibbles as raw values.
/// wire: the frame as sent (classic, or its FD frame); f: the classic frame it carries.
template <class M>
json frame_record(const CanFrame& wire, const CanFrame& f, const MessageSpec& spec) {
  M m{};
  CodecError err;
  if (decode(f, m, &err) != CodecStatus::kOk) {
    std::fprintf(stderr, "can_dbc_tool: %s does not decode its own frame (%s)\n", spec.name, err.signal);
    std::exit(1);
  }
  json values = json::object();
  for (const SignalSpec& s : spec.signals) {
    if (&s == &spec.signals[kSigCrc] || &s == &spec.signals[kSigCounter] || s.spare) {
      values[s.name] = static_cast<double>(get_bits(s, f.data.data()));
    }
  }
  if (wire.fd()) {  // the FD frame's own CRC-16
    values[spec.signals[kSigCrc].name] = static_cast<double>(wire.data[0] | (wire.data[1] << 8));
  }
  for (const test::Field<M>& fl : test::Fields<M>::kAll) {
    values[test::signal_of(spec, fl, m)->name] = fl.get(m);
  }
  return json{{"id", wire.id}, {"name", spec.name}, {"data", hex(wire)}, {"signals", values}};
}

template <class M>
void add_frame(const M& m, std::uint8_t counter, const MessageSpec& spec, WireFormat w, json& out) {
  CanFrame f;
  CodecError err;
  if (encode(m, counter, f, &err) != CodecStatus::kOk) {
    std::fprintf(stderr, "can_dbc_tool: %s does not encode: %s = %g\n", spec.name, err.signal, err.value);
    std::exit(1);
  }
  CanFrame wire = f;
  if (w == WireFormat::kFd) {
    e2e_protect(w, spec.id, counter, wire);
    CanFrame back;
    classic_frame_of(spec.id, wire, back);
    if (!(back == f)) {
      std::fprintf(stderr, "can_dbc_tool: %s: the FD frame does not carry its classic frame\n", spec.name);
      std::exit(1);
    }
  }
  out.push_back(frame_record<M>(wire, f, spec));
}

/// Per message: every field at its minimum, every field at its maximum, and random ones (the
/// handover: every entry at its bounds and at random values).
int write_frames(const char* path, WireFormat w) {
  std::mt19937_64 rng(1969);
  json out = json::array();
  test::for_each_message_type([&](auto proto, MsgId id) {
    using M = decltype(proto);
    const MessageSpec& spec = *message_spec(id);
    const int variants = std::is_same_v<M, HandoverEntry> ? kHandoverEntries : 1;
    for (int v = 0; v < variants; ++v) {
      for (const int which : {0, 1}) {  // all at min, all at max
        M m = test::random_message<M>(rng);
        if constexpr (std::is_same_v<M, HandoverEntry>) {
          m.index = static_cast<HandoverIndex>(v);
        }
        for (const test::Field<M>& fl : test::Fields<M>::kAll) {
          const SignalSpec* s = test::signal_of(spec, fl, m);
          if (s->mux != kMultiplexor) {
            fl.set(m, which == 0 ? s->min : s->max);
          }
        }
        add_frame(m, static_cast<std::uint8_t>(which == 0 ? 0 : 14), spec, w, out);
      }
      for (int n = 0; n < 6; ++n) {
        M m = test::random_message<M>(rng);
        if constexpr (std::is_same_v<M, HandoverEntry>) {
          m.index = static_cast<HandoverIndex>(v);
          m.value = test::random_value(kHandoverSignals[HandoverSig::kEntry0 + static_cast<std::size_t>(v)], rng);
        }
        add_frame(m, static_cast<std::uint8_t>(n + 1), spec, w, out);
      }
    }
  });
  std::ofstream(path) << out.dump(1) << "\n";
  std::printf("can_dbc_tool: %zu frames written to %s\n", out.size(), path);
  return 0;
}

/// Compares the parser's JSON (dbc_check.mjs) with the tables; prints every difference.
int check(const char* path, WireFormat w) {
  const bool fd = w == WireFormat::kFd;
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "can_dbc_tool: cannot read %s\n", path);
    return 1;
  }
  const json dbc = json::parse(in);
  int differences = 0;
  const auto differ = [&differences](const std::string& what) {
    std::fprintf(stderr, "DBC and codec differ: %s\n", what.c_str());
    ++differences;
  };
  const auto near = [](double a, double b, double tol) { return std::abs(a - b) <= tol; };
  if (dbc.value("baudrate", 0) != 1000000) {
    differ("the bus's Baudrate attribute is not 1000000");
  }
  // (canmatrix does not report BusType; candied does not report FD frames.)
  if (dbc.contains("bus_type") && dbc.at("bus_type") != (fd ? "CAN FD" : "CAN")) {
    differ("the bus's BusType attribute is " + dbc.at("bus_type").dump());
  }
  if (fd && dbc.value("baudrate_fd", 0) != 5000000) {
    differ("the bus's BaudrateCANFD attribute is not 5000000");
  }
  std::map<std::uint32_t, json> by_id;
  for (const json& m : dbc.at("messages")) {
    by_id[m.at("id").get<std::uint32_t>()] = m;
  }
  if (by_id.size() != kMessageCount) {
    differ("the DBC has " + std::to_string(by_id.size()) + " messages, the codec " + std::to_string(kMessageCount));
  }
  int signals = 0;
  for (const MessageSpec& spec : kMessageSpecs) {
    const auto it = by_id.find(static_cast<std::uint32_t>(spec.id));
    const std::string mname = spec.name;
    if (it == by_id.end()) {
      differ(mname + ": not in the DBC");
      continue;
    }
    const json& m = it->second;
    if (m.at("name") != mname) differ(mname + ": named " + m.at("name").get<std::string>() + " in the DBC");
    if (m.at("dlc") != (fd ? kFdFrameBytes : kFrameBytes)) differ(mname + ": DLC " + m.at("dlc").dump());
    if (m.value("frame_format", std::string()) != (fd ? "StandardCAN_FD" : "")) {
      differ(mname + ": VFrameFormat " + m.value("frame_format", std::string()));
    }
    if (m.value("brs", -1) != (fd ? 1 : -1)) differ(mname + ": CANFD_BRS " + std::to_string(m.value("brs", -1)));
    if (m.contains("fd") && m.at("fd") != fd) differ(mname + ": an FD frame to the parser: " + m.at("fd").dump());
    if (m.at("transmitter") != spec.transmitter) differ(mname + ": sent by " + m.at("transmitter").dump());
    if (m.at("cycle_ms") != spec.cycle_ms) differ(mname + ": GenMsgCycleTime " + m.at("cycle_ms").dump());
    if (m.at("comment").get<std::string>().empty()) differ(mname + ": no comment");
    std::map<std::string, json> sigs;
    for (const json& s : m.at("signals")) {
      sigs[s.at("name").get<std::string>()] = s;
    }
    if (sigs.size() != spec.signals.size()) {
      differ(mname + ": " + std::to_string(sigs.size()) + " signals in the DBC, " +
             std::to_string(spec.signals.size()) + " in the codec");
    }
    const std::string receiver = std::string(spec.transmitter) == "Bench" ? "Board" : "Bench";
    for (std::size_t k = 0; k < spec.signals.size(); ++k) {
      const SignalSpec s = fd ? fd_signal(spec.signals[k], k) : spec.signals[k];
      const std::string name = mname + "." + s.name;
      const auto sit = sigs.find(s.name);
      if (sit == sigs.end()) {
        differ(name + ": not in the DBC");
        continue;
      }
      ++signals;
      const json& d = sit->second;
      const std::string mux = s.mux == kMultiplexor ? "M" : s.mux >= 0 ? "m" + std::to_string(s.mux) : "";
      if (d.at("start_bit") != s.start_bit) differ(name + ": start bit " + d.at("start_bit").dump());
      if (d.at("length") != s.length) differ(name + ": length " + d.at("length").dump());
      if (d.at("byte_order") != "Intel") differ(name + ": byte order " + d.at("byte_order").dump());
      if (d.at("signed") != s.is_signed) differ(name + ": signedness " + d.at("signed").dump());
      if (d.at("float32") != s.is_float32) differ(name + ": float32 " + d.at("float32").dump());
      if (d.at("mux") != mux) differ(name + ": multiplex " + d.at("mux").dump() + ", codec '" + mux + "'");
      if (d.at("unit") != s.unit) differ(name + ": unit " + d.at("unit").dump() + ", codec '" + s.unit + "'");
      if (d.at("receivers") != json::array({receiver})) differ(name + ": receivers " + d.at("receivers").dump());
      if (d.at("comment").get<std::string>().empty()) differ(name + ": no comment");
      const double scale = d.at("scale").get<double>();
      const double offset = d.at("offset").get<double>();
      const double mn = d.at("min").get<double>();
      const double mx = d.at("max").get<double>();
      // Scale and offset to 1e-12 relative; bounds to a millionth of a step (float32: 1e-12 relative).
      if (!near(scale, s.scale, 1e-12 * s.scale)) differ(name + ": scale " + d.at("scale").dump());
      if (!near(offset, s.offset, 1e-12 * s.scale)) differ(name + ": offset " + d.at("offset").dump());
      const double btol = s.is_float32 ? 1e-12 * spec::kFloat32Max : 1e-6 * s.scale;
      if (!near(mn, s.min, btol)) differ(name + ": min " + d.at("min").dump());
      if (!near(mx, s.max, btol)) differ(name + ": max " + d.at("max").dump());
      // A code signal has a value table naming each of its values.
      if (d.contains("values") && !d.at("values").is_null()) {
        const json& vt = d.at("values");
        for (std::int64_t v = raw_min(s); v <= raw_max(s); ++v) {
          if (!vt.contains(std::to_string(v))) differ(name + ": value table lacks " + std::to_string(v));
        }
        if (static_cast<std::int64_t>(vt.size()) != raw_max(s) - raw_min(s) + 1) differ(name + ": value table size");
      }
    }
  }
  for (const char* coded : {"CommandCode", "BoardState", "Phase", "HandoverIndex", "HandoverCheck"}) {
    bool found = false;
    for (const json& m : dbc.at("messages")) {
      for (const json& s : m.at("signals")) {
        found = found || (s.at("name") == coded && s.contains("values") && !s.at("values").is_null());
      }
    }
    if (!found) differ(std::string(coded) + ": no VAL_ table");
  }
  std::printf("can_dbc_tool: %zu messages, %d signals compared with the codec's tables: %d differences\n", by_id.size(),
              signals, differences);
  return differences == 0 ? 0 : 1;
}

/// Seed corpus: files of the fuzzer's record format (can_decode_fuzz.cpp), one message each,
/// three valid frames per file.
int write_seeds(const std::string& dir) {
  std::mt19937_64 rng(2026);
  int files = 0;
  test::for_each_message_type([&](auto proto, MsgId id) {
    using M = decltype(proto);
    std::vector<std::uint8_t> bytes;
    for (std::uint8_t counter = 0; counter < 3; ++counter) {
      CanFrame f;
      if (encode(test::random_message<M>(rng), counter, f) != CodecStatus::kOk) {
        std::exit(1);
      }
      bytes.push_back(static_cast<std::uint8_t>(f.id & 0xFF));
      bytes.push_back(static_cast<std::uint8_t>(f.id >> 8));
      bytes.push_back(f.len);
      bytes.push_back(f.flags);
      bytes.insert(bytes.end(), f.data.begin(), f.data.begin() + 8);
      bytes.push_back(5);  // ms since the previous frame
    }
    std::ofstream(dir + "/" + message_name(id) + ".bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    ++files;
  });
  std::printf("can_dbc_tool: %d seed files written to %s\n", files, dir.c_str());
  return 0;
}

}  // namespace
}  // namespace lunar::hil

int main(int argc, char** argv) {
  const std::string cmd = argc > 2 ? argv[1] : "";
  const bool fd = argc > 2 && std::string(argv[2]) == "--fd";
  if (fd && argc < 4) {
    std::fprintf(stderr, "usage: can_dbc_tool %s --fd FILE\n", cmd.c_str());
    return 2;
  }
  const lunar::hil::WireFormat w = fd ? lunar::hil::WireFormat::kFd : lunar::hil::WireFormat::kClassic;
  const char* arg = argv[fd ? 3 : 2];
  if (cmd == "frames") return lunar::hil::write_frames(arg, w);
  if (cmd == "check") return lunar::hil::check(arg, w);
  if (cmd == "seeds") return lunar::hil::write_seeds(arg);
  std::fprintf(stderr, "usage: can_dbc_tool frames [--fd] OUT.json | check [--fd] DBC.json | seeds DIR\n");
  return 2;
}
