// lunar-dds-probe: a passive DDS participant that records what discovery announces on a domain.
//
// It joins the domain with the bench's loopback-only participant profile and nothing else: no
// topic, no reader, no writer. Its listener records every participant (GUID prefix -> name) and
// every remote reader and writer (GUID prefix, topic, type) ever announced, including endpoints
// removed later. After --duration-s of wall time, or on SIGINT/SIGTERM, it deletes its participant
// and prints one JSON object per endpoint and line:
//   {"participant": NAME, "guid_prefix": "01.0f....", "pid16": N, "kind": "reader"|"writer",
//    "topic": TOPIC, "type": TYPE}
// pid16 is the low 16 bits of the announcing process's PID, which Fast DDS 2.x puts in bytes 4-5 of
// the GUID prefix of its own participants (null for other vendors): it ties an endpoint to a
// process even when the participant announces no name of its own.
//
// As an intruder: --inject-abort RUN_ID also writes a BenchControl CMD_ABORT for that run every
// 100 ms from a second participant (the bench's control writer profile), and --inject-report FILE
// gets {"writes": N, "max_matched_readers": M}. With --secure DIR --identity NAME both
// participants use DDS Security with NAME's certificate from DIR (deploy/security/make-security.sh).
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/common/VendorId_t.hpp>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "lunar/common/errors.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/participant.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/dds/waker.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

/// Command line of the probe.
struct ProbeOptions {
  int domain_id = -1;
  std::string profiles_file;
  std::string profile = "lunar_participant";
  double duration_s = 30.0;
  std::string out_file;  ///< empty: stdout
  std::optional<std::uint64_t> inject_abort_run_id;
  std::string inject_report;
  std::string security_dir;
  std::string identity = "probe";
};

/// One endpoint as discovery announced it.
struct Endpoint {
  std::string kind;  ///< "reader" or "writer"
  rtps::GuidPrefix_t prefix;
  std::string topic;
  std::string type;
};

std::string prefix_hex(const rtps::GuidPrefix_t& p) {
  std::string s;
  for (std::size_t i = 0; i < rtps::GuidPrefix_t::size; ++i) {
    char b[4];
    std::snprintf(b, sizeof(b), i == 0 ? "%02x" : ".%02x", static_cast<unsigned>(p.value[i]));
    s += b;
  }
  return s;
}

/// Low 16 bits of the PID of a Fast DDS participant's process (GUID prefix bytes 4-5, little endian).
std::optional<unsigned> pid16(const rtps::GuidPrefix_t& p) {
  if (p.value[0] != rtps::c_VendorId_eProsima[0] || p.value[1] != rtps::c_VendorId_eProsima[1]) {
    return std::nullopt;
  }
  return static_cast<unsigned>(p.value[4]) | (static_cast<unsigned>(p.value[5]) << 8U);
}

/// Records discovery callbacks (called from Fast DDS threads).
class DiscoveryRecorder : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant* /*participant*/,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT &&
        info.status != rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    names_[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
  }

  void on_subscriber_discovery(fdds::DomainParticipant* /*participant*/, rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER ||
        info.status == rtps::ReaderDiscoveryInfo::CHANGED_QOS_READER) {
      record("reader", info.info.guid(), info.info.topicName().to_string(), info.info.typeName().to_string());
    }
  }

  void on_publisher_discovery(fdds::DomainParticipant* /*participant*/, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER ||
        info.status == rtps::WriterDiscoveryInfo::CHANGED_QOS_WRITER) {
      record("writer", info.info.guid(), info.info.topicName().to_string(), info.info.typeName().to_string());
    }
  }

  /// Writes one JSON line per endpoint ever announced; returns the number of lines.
  std::size_t write(std::ostream& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [guid, e] : endpoints_) {
      const auto name = names_.find(e.prefix);
      const auto pid = pid16(e.prefix);
      nlohmann::json j;
      j["participant"] = name == names_.end() ? nlohmann::json() : nlohmann::json(name->second);
      j["guid_prefix"] = prefix_hex(e.prefix);
      j["pid16"] = pid ? nlohmann::json(*pid) : nlohmann::json();
      j["kind"] = e.kind;
      j["topic"] = e.topic;
      j["type"] = e.type;
      out << j.dump() << "\n";
    }
    return endpoints_.size();
  }

  std::size_t participants() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return names_.size();
  }

 private:
  void record(const char* kind, const rtps::GUID_t& guid, std::string topic, std::string type) {
    std::lock_guard<std::mutex> lock(mutex_);
    endpoints_.try_emplace(guid, Endpoint{kind, guid.guidPrefix, std::move(topic), std::move(type)});
  }

  mutable std::mutex mutex_;
  std::map<rtps::GuidPrefix_t, std::string> names_;
  std::map<rtps::GUID_t, Endpoint> endpoints_;
};

ProbeOptions parse_options(int argc, char** argv) {
  ProbeOptions o;
  CLI::App app("lunar-dds-probe: records the participants, readers and writers DDS discovery announces");
  app.add_option("--domain", o.domain_id, "DDS domain id (default $LUNAR_DOMAIN or 0)")->check(CLI::Range(0, 232));
  app.add_option("--profiles", o.profiles_file, "Fast DDS XML profiles (default $LUNAR_DDS_PROFILES)")
      ->check(CLI::ExistingFile);
  app.add_option("--duration-s", o.duration_s, "wall time to listen, s (SIGINT/SIGTERM end it earlier)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--out", o.out_file, "file of the JSON lines (default stdout)");
  auto* inject = app.add_option("--inject-abort", o.inject_abort_run_id,
                                "also write a BenchControl CMD_ABORT for this run id every 100 ms (an intruder's)");
  app.add_option("--inject-report", o.inject_report,
                 "with --inject-abort: write {\"writes\", \"max_matched_readers\"} to this JSON file")
      ->needs(inject);
  auto* secure =
      app.add_option("--secure", o.security_dir, "DDS Security with --identity's certificate from this folder")
          ->check(CLI::ExistingDirectory);
  app.add_option("--identity", o.identity, "with --secure: the certificate's name (default probe)")->needs(secure);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e) == 0 ? 0 : lunar::kExitBadInput);
  }
  if (o.profiles_file.empty()) {
    o.profiles_file = lunar::dds::default_profiles_file();
  }
  o.domain_id = lunar::dds::resolve_domain_id(o.domain_id);
  return o;
}

/// The bench's participant QoS from the profiles file, refused unless it is loopback-only (no
/// builtin transports, hence no multicast on other interfaces).
fdds::DomainParticipantQos loopback_qos(const ProbeOptions& o) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (!std::ifstream(o.profiles_file)) {
    throw lunar::dds::DdsError("cannot read DDS profiles file " + o.profiles_file);
  }
  if (factory->load_XML_profiles_file(o.profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw lunar::dds::DdsError("cannot load DDS profiles file " + o.profiles_file);
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(o.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw lunar::dds::DdsError("no participant profile " + o.profile + " in " + o.profiles_file);
  }
  const auto& builtin = qos.wire_protocol().builtin;
  if (qos.transport().use_builtin_transports || !builtin.metatrafficMulticastLocatorList.empty() ||
      builtin.initialPeersList.empty()) {
    throw lunar::dds::DdsError("profile " + o.profile + " in " + o.profiles_file +
                               " is not loopback-only (builtin transports, multicast or no initial peer)");
  }
  qos.name("lunar-dds-probe");
  if (!o.security_dir.empty()) {
    for (auto& [k, v] : lunar::dds::security_properties(o.security_dir, o.identity)) {
      qos.properties().properties().emplace_back(k, v);
    }
  }
  return qos;
}

int run(const ProbeOptions& o) {
  std::ofstream file;
  if (!o.out_file.empty()) {
    file.open(o.out_file);
    if (!file) {
      throw lunar::ConfigError("--out = " + o.out_file + ": cannot write");
    }
  }
  std::ostream& out = o.out_file.empty() ? std::cout : file;

  lunar::dds::Waker waker;
  lunar::dds::ShutdownSignal shutdown(&waker);  // before any DDS thread exists
  const fdds::DomainParticipantQos qos = loopback_qos(o);
  DiscoveryRecorder recorder;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant =
      factory->create_participant(o.domain_id, qos, &recorder, fdds::StatusMask::all());
  if (participant == nullptr) {
    throw lunar::dds::DdsError("cannot create participant with profile " + o.profile + " on domain " +
                               std::to_string(o.domain_id));
  }
  std::cerr << "lunar-dds-probe: listening on domain " << o.domain_id << " for " << o.duration_s << " s\n";
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.duration_s));
  if (o.inject_abort_run_id) {
    // The intruder's writer: the bench's own control QoS, so that only security can keep it out.
    lunar::dds::Participant intruder(
        {o.domain_id, o.profiles_file, o.profile, "lunar-dds-probe-intruder", -1, o.security_dir, o.identity});
    lunar::dds::Writer<lunar::msg::BenchControl> w(intruder, "lunar_control_writer");
    lunar::msg::BenchControl abort;
    abort.command(lunar::msg::CMD_ABORT);
    abort.run_id(*o.inject_abort_run_id);
    int writes = 0;
    int max_matched = 0;
    while (!shutdown.requested() && std::chrono::steady_clock::now() < until) {
      max_matched = std::max(max_matched, w.matched());
      if (w.write(abort)) {
        ++writes;
      }
      waker.wait_for([&] { return shutdown.requested(); }, std::chrono::milliseconds(100));
    }
    std::cerr << "lunar-dds-probe: " << writes << " CMD_ABORT written for run " << *o.inject_abort_run_id
              << ", at most " << max_matched << " readers matched\n";
    if (!o.inject_report.empty()) {
      std::ofstream report(o.inject_report);
      report << nlohmann::json{{"writes", writes}, {"max_matched_readers", max_matched}}.dump() << "\n";
      if (!report) {
        throw lunar::ConfigError("--inject-report = " + o.inject_report + ": cannot write");
      }
    }
  } else {
    waker.wait_for([&] { return shutdown.requested(); }, until - std::chrono::steady_clock::now());
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);  // stops the discovery threads before the recorder goes

  const std::size_t n = recorder.write(out);
  out.flush();
  std::cerr << "lunar-dds-probe: " << recorder.participants() << " participants, " << n << " endpoints"
            << (shutdown.requested() ? " (stopped by signal)" : "") << "\n";
  return out ? lunar::kExitOk : lunar::kExitServiceFailed;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_options(argc, argv));
  } catch (const lunar::ConfigError& e) {
    std::cerr << "lunar-dds-probe: " << e.what() << "\n";
    return lunar::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lunar-dds-probe: " << e.what() << "\n";
    return lunar::kExitServiceFailed;
  }
}
