// The raw Fast DDS baseline of the lockstep: a ping-pong between two processes with samples of
// the bench's sizes and the bench's lockstep QoS (deploy/profiles, lunar_lockstep_writer/_reader),
// without any of the bench's logic: the ping process writes a TruthState (the plant's sample,
// the largest of a bus step), the pong process answers each with a ThrustCommand (the flight
// computer's), and each side blocks in DataReader::wait_for_unread_message between samples.
// Prints JSON: round-trip times (median, p90, p99) and the one-way hop (half the median).
// --secure DIR: both participants under DDS Security with the certificates of
// deploy/security/make-security.sh, the ping as the plant and the pong as the sensor emulator
// (the permissions grant them nothing else): the ping is a TruthState on lunar/TruthState and the
// answer an ImuSample on lunar/ImuSample. --participant-profile and --pong-run place the pong on
// another host (lunar_hosts_participant; ip netns exec NS).
//
// usage: bench_dds_pingpong [--profiles FILE] [--participant-profile NAME] [--domain N] [--count N]
//        [--warmup N] [--secure DIR] [--pong-run WORD]...
//        (starts the pong process itself, through the --pong-run prefix; --role pong is that child)
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/participant.hpp"
#include "lunar/dds/topics.hpp"

namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

struct Options {
  std::string profiles;
  std::string participant_profile = "lunar_participant";
  std::string security_dir;           ///< "": plain
  std::vector<std::string> pong_run;  ///< the pong's command prefix (another host)
  int domain = 61;
  int count = 20000;
  int warmup = 500;
  std::string role = "ping";
};

template <class T>
DataWriter* make_writer(lunar::dds::Participant& p, const std::string& topic) {
  auto* t = p.topic(topic, TypeSupport(new typename lunar::dds::TopicTraits<T>::PubSubType()));
  DataWriter* w = p.publisher()->create_datawriter_with_profile(t, "lunar_lockstep_writer");
  if (w == nullptr) throw lunar::dds::DdsError("cannot create writer on " + topic);
  return w;
}

template <class T>
DataReader* make_reader(lunar::dds::Participant& p, const std::string& topic) {
  auto* t = p.topic(topic, TypeSupport(new typename lunar::dds::TopicTraits<T>::PubSubType()));
  DataReader* r = p.subscriber()->create_datareader_with_profile(t, "lunar_lockstep_reader");
  if (r == nullptr) throw lunar::dds::DdsError("cannot create reader on " + topic);
  return r;
}

/// Blocks until one sample is taken into out; false after 10 s without one.
template <class T>
bool take_one(DataReader* r, T& out) {
  SampleInfo info;
  while (true) {
    if (r->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
      continue;
    }
    if (!r->wait_for_unread_message(eprosima::fastrtps::Duration_t(10, 0))) return false;
  }
}

bool wait_matched(DataWriter* w, DataReader* r) {
  for (int i = 0; i < 1000; ++i) {
    PublicationMatchedStatus ps;
    SubscriptionMatchedStatus ss;
    w->get_publication_matched_status(ps);
    r->get_subscription_matched_status(ss);
    if (ps.current_count > 0 && ss.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

/// The participant of one side: secured as identity (plant, imu) with --secure.
lunar::dds::ParticipantOptions side(const Options& o, const std::string& name, const std::string& identity) {
  lunar::dds::ParticipantOptions po{o.domain, o.profiles, o.participant_profile, name};
  if (!o.security_dir.empty()) {
    po.security_dir = o.security_dir;
    po.identity = identity;
  }
  return po;
}

/// The topics: the bench's own under --secure (the only ones the permissions grant), else the
/// benchmark's.
std::string ping_topic(const Options& o) {
  return o.security_dir.empty() ? "bench/ping" : "lunar/TruthState";
}
std::string pong_topic(const Options& o) {
  return o.security_dir.empty() ? "bench/pong" : "lunar/ImuSample";
}

template <class Answer>
int pong(const Options& o) {
  lunar::dds::Participant p(side(o, "pingpong-pong", "imu"));
  DataReader* r = make_reader<lunar::msg::TruthState>(p, ping_topic(o));
  DataWriter* w = make_writer<Answer>(p, pong_topic(o));
  if (!wait_matched(w, r)) return 3;
  lunar::msg::TruthState in;
  Answer out;
  out.header().source("pong");
  for (int i = 0; i < o.count + o.warmup; ++i) {
    if (!take_one(r, in)) return 3;
    out.header().seq(in.header().seq());
    out.header().sim_time_ns(in.header().sim_time_ns());
    w->write(&out);
  }
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  return 0;
}

template <class Answer>
int ping(const Options& o, const std::string& self) {
  std::vector<std::string> argv = o.pong_run;
  argv.insert(argv.end(), {self, "--role", "pong", "--profiles", o.profiles, "--participant-profile",
                           o.participant_profile, "--domain", std::to_string(o.domain), "--count",
                           std::to_string(o.count), "--warmup", std::to_string(o.warmup)});
  if (!o.security_dir.empty()) {
    argv.insert(argv.end(), {"--secure", o.security_dir});
  }
  std::vector<char*> args;
  for (auto& a : argv) {
    args.push_back(a.data());
  }
  args.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    dup2(STDERR_FILENO, STDOUT_FILENO);  // the ping's stdout is the JSON: nothing of the pong in it
    execvp(args[0], args.data());
    _exit(127);
  }
  int rc = 0;
  std::vector<double> rtt_us;
  {
    lunar::dds::Participant p(side(o, "pingpong-ping", "plant"));
    DataWriter* w = make_writer<lunar::msg::TruthState>(p, ping_topic(o));
    DataReader* r = make_reader<Answer>(p, pong_topic(o));
    if (!wait_matched(w, r)) {
      std::cerr << "bench_dds_pingpong: no match within 10 s\n";
      rc = 3;
    }
    lunar::msg::TruthState out;
    out.vehicle("lander");
    out.header().source("plant");
    Answer in;
    rtt_us.reserve(static_cast<std::size_t>(o.count));
    for (int i = 0; rc == 0 && i < o.count + o.warmup; ++i) {
      out.header().seq(static_cast<std::uint32_t>(i + 1));
      out.header().sim_time_ns(5'000'000LL * i);
      const auto t0 = std::chrono::steady_clock::now();
      w->write(&out);
      if (!take_one(r, in) || in.header().seq() != out.header().seq()) {
        std::cerr << "bench_dds_pingpong: answer " << i << " missing or out of order\n";
        rc = 3;
        break;
      }
      if (i >= o.warmup) {
        rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      }
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "bench_dds_pingpong: failed (pong exit " << status << ")\n";
    return 3;
  }
  const double med = percentile(rtt_us, 0.5);
  nlohmann::json j;
  j["benchmark"] = "dds_pingpong";
  j["samples"] = {{"ping", "lunar::msg::TruthState"},
                  {"pong", o.security_dir.empty() ? "lunar::msg::ThrustCommand" : "lunar::msg::ImuSample"}};
  lunar::msg::TruthState ts;
  ts.vehicle("lander");
  ts.header().source("plant");
  Answer tc;
  tc.header().source("pong");
  j["ping_cdr_bytes"] = lunar::dds::serialize(ts).size();
  j["pong_cdr_bytes"] = lunar::dds::serialize(tc).size();
  j["qos"] = "lunar_lockstep_writer / lunar_lockstep_reader";
  j["participant_profile"] = o.participant_profile;
  j["secure"] = !o.security_dir.empty();
  j["topics"] = {ping_topic(o), pong_topic(o)};
  j["round_trips"] = rtt_us.size();
  j["rtt_median_us"] = med;
  j["rtt_p90_us"] = percentile(rtt_us, 0.9);
  j["rtt_p99_us"] = percentile(rtt_us, 0.99);
  j["hop_median_us"] = med / 2.0;
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.profiles = lunar::dds::default_profiles_file();
  CLI::App app{"raw Fast DDS ping-pong between two processes with the bench's samples and lockstep QoS"};
  app.add_option("--profiles", o.profiles, "Fast DDS XML profiles")->check(CLI::ExistingFile);
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--count", o.count, "timed round trips")->check(CLI::Range(10, 10'000'000));
  app.add_option("--warmup", o.warmup, "untimed round trips first")->check(CLI::Range(0, 1'000'000));
  app.add_option("--role", o.role, "ping (default: forks the pong) or pong")->check(CLI::IsMember({"ping", "pong"}));
  app.add_option("--participant-profile", o.participant_profile, "participant profile of both sides");
  app.add_option("--secure", o.security_dir, "DDS Security from this folder (deploy/security/make-security.sh)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--pong-run", o.pong_run, "a word of the pong's command prefix (repeatable: --pong-run ip ...)");
  CLI11_PARSE(app, argc, argv);
  try {
    // The pong is this executable again, by its real path (it may start in another namespace).
    std::error_code ec;
    const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    if (o.role == "pong") {
      return o.security_dir.empty() ? pong<lunar::msg::ThrustCommand>(o) : pong<lunar::msg::ImuSample>(o);
    }
    return o.security_dir.empty() ? ping<lunar::msg::ThrustCommand>(o, self) : ping<lunar::msg::ImuSample>(o, self);
  } catch (const std::exception& e) {
    std::cerr << "bench_dds_pingpong: " << e.what() << "\n";
    return 3;
  }
}
