#include "node/imu_node.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "lunar/common/applied.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/lockstep.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/imu/imu_core.hpp"
#include "lunar/imu/resume.hpp"

namespace lunar::imu {
namespace {

using namespace std::chrono_literals;

/// How long a resumed emulator waits for its endpoints to match before it gives up (inside the
/// plant's lockstep timeout, 15 s by default, so the emulator names its own failure first).
constexpr std::chrono::seconds kResumeMatchTimeout{10};
/// How long a resumed emulator waits for the plant's replay, or for a truth missing between
/// those it holds, before it fails.
constexpr std::chrono::seconds kResumeStallTimeout{5};

TruthInput to_core(const msg::TruthState& m) {
  TruthInput t;
  t.t_ns = m.header().sim_time_ns();
  t.interval_start_ns = m.interval_start_ns();
  t.r_I_m = vec_from_array(m.r_I_m());
  t.v_I_mps = vec_from_array(m.v_I_mps());
  t.q_IB = quat_from_array(m.q_IB());
  t.dv_B_mps = vec_from_array(m.dv_B_mps());
  t.dtheta_B_rad = vec_from_array(m.dtheta_B_rad());
  t.contact = m.contact();
  return t;
}

/// A sensor sample's header. Its seq is its instant in periods (t / period: 1, 2, ... as the
/// sensor's samples come): a restarted emulator numbers its samples as the killed one did, so
/// a sample sent by both has one seq, and a recorder sees the repeat, not a gap.
void stamp(msg::SampleHeader& h, std::int64_t t_ns, std::int64_t period_ns) {
  h.sim_time_ns(t_ns);
  h.seq(static_cast<std::uint32_t>(t_ns / period_ns));
  h.source("imu");
}

}  // namespace

int run_imu_node(const dds::ServiceOptions& opts) {
  if (opts.resume && opts.realtime) {
    throw ConfigError("--resume: a sensor emulator resumes only in lockstep (not with --realtime)");
  }
  const Scenario sc = load_scenario(opts.scenario_file);
  ImuCore core(Config{sc});
  // The sensors' configuration as the core holds it (a campaign checks each parameter it set).
  if (const std::string e = write_applied(opts.out_dir, "imu", core.applied_values()); !e.empty()) {
    spdlog::warn("applied parameters not written: {}", e);
  }

  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.domain_id), opts.profiles_file,
                                dds::participant_profile(opts, "lunar_participant"), "imu", opts.participant_id,
                                opts.security_dir});
  const std::string wprof = opts.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Writer<msg::ImuSample> imu_w(participant, wprof, &waker);
  dds::Writer<msg::AltimeterSample> alt_w(participant, wprof, &waker);
  dds::Writer<msg::VelocimeterSample> vel_w(participant, wprof, &waker);
  dds::HeartbeatPublisher heartbeat(participant, "imu", &waker);
  dds::RunControl control(participant, opts.run_id, &waker);
  dds::Lockstep lockstep(waker, shutdown, control, heartbeat, dds::Lockstep::Role::kFollower);

  const RatesConfig& rates = sc.rates;
  std::atomic<std::uint64_t> steps{0};
  std::atomic<std::uint64_t> errors{0};
  std::atomic<std::int64_t> done_ns{-1};  // newest truth answered
  // Each truth sample is answered as it arrives, in the DDS receive thread (no hand-over to
  // this thread: one wake-up per sample less on the lockstep's critical path). The core is
  // touched only there; this thread reports health and watches for the end. A write that
  // blocks there on a full history (a reader 20000 samples behind) also holds up the
  // acknowledgements that would free it: it fails after the writer's max_blocking_time and the
  // run fails with "write refused". Answering in this thread instead was tried: no faster, and
  // beside a second bench one run of three crawled past its 150 s bound instead of failing
  // (tests/bench/README.md).
  const auto answer = [&](const TruthInput& truth, std::uint32_t truth_seq) {
    const std::int64_t t_ns = truth.t_ns;
    const std::uint64_t rejected_before = core.rejected_inputs();
    const Outputs out = core.step(t_ns, truth);
    if (core.rejected_inputs() != rejected_before) {
      errors.fetch_add(1);
      spdlog::warn("rejected TruthState seq {} at t = {} ns (non-finite or out of sequence)", truth_seq, t_ns);
    }
    bool ok = true;
    // The altimeter and velocimeter before the IMU: in real time guidance runs its cycle as
    // soon as the IMU sample of its time is in, so the others of that time must be there first
    // (in lockstep it waits for every sample due, whatever the order).
    if (out.altimeter) {
      msg::AltimeterSample a;
      a.sensor("altimeter");
      stamp(a.header(), out.altimeter->t_ns, rates.altimeter_period_ns);
      a.range_m(out.altimeter->range_m);
      a.beam_B(to_array(out.altimeter->beam_B));
      a.valid(out.altimeter->valid);
      a.status(out.altimeter->status);
      a.contact(out.altimeter->contact);
      ok = alt_w.write(a) && ok;
    }
    if (out.velocimeter) {
      msg::VelocimeterSample v;
      v.sensor("velocimeter");
      stamp(v.header(), out.velocimeter->t_ns, rates.velocimeter_period_ns);
      v.v_rel_B_mps(to_array(out.velocimeter->v_rel_B_mps));
      v.valid(out.velocimeter->valid);
      v.status(out.velocimeter->status);
      v.beam_los_mps(out.velocimeter->beam_los_mps);
      v.beam_valid_mask(out.velocimeter->beam_valid_mask);
      ok = vel_w.write(v) && ok;
    }
    if (out.imu) {
      msg::ImuSample s;
      s.sensor(sc.sensors.imu);
      stamp(s.header(), out.imu->t_ns, rates.imu_period_ns);
      s.interval_ns(out.imu->interval_ns);
      s.dv_B_mps(to_array(out.imu->dv_B_mps));
      s.dtheta_B_rad(to_array(out.imu->dtheta_B_rad));
      s.compensated(out.imu->compensated);
      s.status(out.imu->status);
      ok = imu_w.write(s) && ok;
    }
    if (!ok) {
      errors.fetch_add(1);
      spdlog::error("write refused at t = {} ns", t_ns);
    }
    done_ns.store(std::max(done_ns.load(), t_ns));
    steps.fetch_add(1);
  };
  // Resumed: both topics' samples go through the intake, in the plant's order, under one lock
  // (two readers' handlers may run at once in two receive threads).
  std::mutex resume_mutex;
  ResumeIntake intake;
  bool resumed = false;
  const auto answer_in_order = [&] {
    while (auto next = intake.next()) {
      if (!resumed) {
        // The first truth answered: the IMU's interval starts where its increments start.
        core.reset(next->second.interval_start_ns);
        resumed = true;
        spdlog::info("resuming at the plant's truth seq {} (t = {} ns), from its replay", next->first,
                     next->second.t_ns);
      }
      answer(next->second, next->first);
    }
  };
  const auto offer = [&](const msg::TruthState& m, bool replayed) {
    std::lock_guard<std::mutex> lock(resume_mutex);
    const std::uint64_t overflows_before = intake.overflows();
    intake.offer(m.header().seq(), to_core(m), replayed);
    if (intake.overflows() != overflows_before) {
      errors.fetch_add(1);
      spdlog::error("resume: TruthState seq {} refused: {} held already (the intake is full)", m.header().seq(),
                    intake.held());
    }
    answer_in_order();
  };
  // The readers hand each sample to its answer from their creation on: a replay written as soon
  // as the plant matched the reader is never queued where nobody reads. The truth reader is made
  // first: its match is what lets the plant serve the replay (plant_node.cpp).
  dds::Reader<msg::TruthState> truth_r(participant, rprof, &waker, dds::TopicTraits<msg::TruthState>::kName,
                                       [&](const msg::TruthState& m) {
                                         if (opts.resume) {
                                           offer(m, false);
                                         } else {
                                           answer(to_core(m), m.header().seq());
                                         }
                                       });
  // A restarted emulator answers the plant's replay first (resume.hpp); reliable as in lockstep.
  std::optional<dds::Reader<msg::TruthState>> replay_r;
  if (opts.resume) {
    replay_r.emplace(participant, "lunar_lockstep_reader", &waker, dds::kTruthReplayTopic,
                     [&](const msg::TruthState& m) { offer(m, true); });
  }
  const auto missing = [&]() -> std::string {
    std::string m;
    if (truth_r.matched() < 1) m += " TruthState writer (plant)";
    if (replay_r && replay_r->matched() < 1) m += " replayed TruthState writer (plant)";
    // The plant reads the IMU only in real time (to count late samples); lockstep needs no
    // answer from the sensors, only guidance does.
    if (imu_w.matched() < (opts.realtime ? 3 : 2)) {
      m += opts.realtime ? " ImuSample readers (guidance, plant, monitor)" : " ImuSample readers (guidance, monitor)";
    }
    if (alt_w.matched() < 2) m += " AltimeterSample readers (guidance, monitor)";
    if (vel_w.matched() < 2) m += " VelocimeterSample readers (guidance, monitor)";
    if (control.matched() < 1) m += " BenchControl writer (bench)";
    return m;
  };
  truth_r.wake_from(std::numeric_limits<std::int64_t>::max());  // wake this thread only for the end
  if (replay_r) {
    replay_r->wake_from(std::numeric_limits<std::int64_t>::max());
    // No START: the run is under way. Ready once every endpoint matched (a sample written
    // before its readers are known would be lost), within the discovery's bound.
    const auto t0 = std::chrono::steady_clock::now();
    std::string m = missing();
    while (!m.empty() && !lockstep.ended()) {
      if (std::chrono::steady_clock::now() - t0 > kResumeMatchTimeout) {
        spdlog::error("resume: still waiting for{} after {} s", m, kResumeMatchTimeout.count());
        heartbeat.set_state(msg::PROC_FAILED, "resume: waiting for" + m);
        heartbeat.tick(0, 0, 1, 0);
        return kExitServiceFailed;
      }
      heartbeat.set_state(msg::PROC_STARTING, "waiting for" + m);
      heartbeat.tick(0, 0, 0, 0);
      lockstep.await([&] { return missing().empty(); }, 100ms);
      m = missing();
    }
    {
      std::lock_guard<std::mutex> lock(resume_mutex);
      spdlog::info("resumed mid-run: every endpoint matched, {} truth samples held", intake.held());
      intake.open();
      answer_in_order();
    }
    heartbeat.set_state(msg::PROC_RUNNING);
  } else {
    if (lockstep.await_start(missing)) {
      heartbeat.set_state(msg::PROC_RUNNING);
    }
  }
  const auto answered_the_end = [&] {
    const auto end = control.stop_at_ns();
    if (!end) {
      return false;
    }
    truth_r.wake_from(*end);  // STOP named the last instant: wake when its truth is answered
    return done_ns.load() >= *end;
  };
  // Resumed: a replay that never comes, or a truth that never comes while later ones are held,
  // would leave the emulator answering nothing forever: after kResumeStallTimeout it fails
  // (exit 3) naming what it waits for, and the bench restarts it again or ends the run.
  constexpr auto kNotStalled = std::chrono::steady_clock::time_point::max();
  auto stalled_since = kNotStalled;
  std::string stall;
  while (!lockstep.finished(done_ns.load())) {
    lockstep.await(answered_the_end, 100ms);
    heartbeat.tick(steps.load(), 0, errors.load(), done_ns.load());
    if (!replay_r || lockstep.ended()) {
      continue;
    }
    {
      std::lock_guard<std::mutex> lock(resume_mutex);
      stall = !intake.first_seq() ? "no replayed TruthState from the plant"
              : intake.waiting_for_gap()
                  ? fmt::format("TruthState seq {} never came ({} later ones held)", intake.next_seq(), intake.held())
                  : "";
    }
    const auto now = std::chrono::steady_clock::now();
    if (stall.empty()) {
      stalled_since = kNotStalled;
    } else if (stalled_since == kNotStalled) {
      stalled_since = now;
    } else if (now - stalled_since > kResumeStallTimeout) {
      spdlog::error("resume: {} for {} s", stall, kResumeStallTimeout.count());
      heartbeat.set_state(msg::PROC_FAILED, "resume: " + stall);
      heartbeat.tick(steps.load(), 0, errors.load() + 1, done_ns.load());
      return kExitServiceFailed;
    }
  }
  truth_r.set_handler({});
  if (replay_r) {
    replay_r->set_handler({});
    std::lock_guard<std::mutex> lock(resume_mutex);
    spdlog::info("resume: {} truth samples answered from seq {}, {} duplicates dropped, {} refused (intake full)",
                 intake.answered(), intake.first_seq() ? static_cast<std::int64_t>(*intake.first_seq()) : -1,
                 intake.duplicates(), intake.overflows());
  }
  heartbeat.set_state(msg::PROC_STOPPING);
  const int rc = lockstep.exit_code(dds::unacknowledged(dds::kAckTimeoutS, imu_w, alt_w, vel_w));
  spdlog::info("imu stopped: {} truth samples, {} errors", steps.load(), errors.load());
  return rc;
}

}  // namespace lunar::imu
