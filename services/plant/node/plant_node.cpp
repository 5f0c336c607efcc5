#include "node/plant_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "lunar/common/applied.hpp"
#include "lunar/common/duration_stats.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/schedule.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/lockstep.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/plant/plant_core.hpp"

namespace lunar::plant {
namespace {

using namespace std::chrono_literals;

/// Seconds of wall time the plant waits for a due answer in lockstep before it declares the
/// missing participant failed.

msg::TruthState to_msg(const Truth& t, const std::string& vehicle, std::uint32_t seq) {
  msg::TruthState m;
  m.vehicle(vehicle);
  m.header().sim_time_ns(t.t_ns);
  m.header().seq(seq);
  m.header().source("plant");
  m.r_I_m(to_array(t.r_I_m));
  m.v_I_mps(to_array(t.v_I_mps));
  m.q_IB(to_array(t.q_IB));
  m.omega_B_radps(to_array(t.omega_B_radps));
  m.mass_kg(t.mass_kg);
  m.propellant_kg(t.propellant_kg);
  m.thrust_N(t.thrust_N);
  m.altitude_m(t.altitude_m);
  m.v_rel_I_mps(to_array(t.v_rel_I_mps));
  m.interval_start_ns(t.interval_start_ns);
  m.dv_B_mps(to_array(t.dv_B_mps));
  m.dtheta_B_rad(to_array(t.dtheta_B_rad));
  m.engine_on(t.engine_on);
  m.contact(t.contact);
  return m;
}

msg::TouchdownReport to_msg(const Touchdown& td, std::int64_t t_ns, std::uint32_t seq) {
  msg::TouchdownReport m;
  m.header().sim_time_ns(t_ns);
  m.header().seq(seq);
  m.header().source("plant");
  m.outcome(td.reason == EndReason::kContact     ? msg::OUTCOME_CONTACT
            : td.reason == EndReason::kTimeLimit ? msg::OUTCOME_TIME_LIMIT
                                                 : msg::OUTCOME_PROPELLANT_EXHAUSTED);
  m.vertical_speed_mps(td.vertical_speed_mps);
  m.horizontal_speed_mps(td.horizontal_speed_mps);
  m.tilt_deg(td.tilt_deg);
  m.miss_distance_m(td.miss_distance_m);
  m.downrange_error_m(td.downrange_error_m);
  m.crossrange_error_m(td.crossrange_error_m);
  m.propellant_used_kg(td.propellant_used_kg);
  m.propellant_left_kg(td.propellant_left_kg);
  m.time_s(td.time_s);
  m.altitude_m(td.altitude_m);
  return m;
}

/// A ThrustCommand sample is usable when every number is finite.
bool to_core(const msg::ThrustCommand& m, Command& c) {
  const Vec3 u = vec_from_array(m.u_thrust_I());
  double throttle = m.mode() == msg::THRUST_THROTTLE ? m.throttle() : std::numeric_limits<double>::quiet_NaN();
  if (!u.allFinite() || !std::isfinite(throttle)) {
    return false;
  }
  c.engine_on = m.engine_on();
  c.throttle = throttle;
  c.u_thrust_I = u;
  return true;
}

/// Real time: the step timing over the run, in the log and in OUT/plant_timing.json (read by
/// tests/bench/bench_realtime): how late each step started against its deadline, and the
/// period from one step's start to the next, against the bus step.
void write_realtime_timing(const std::string& out_dir, std::int64_t bus_step_ns, std::uint64_t steps,
                           std::uint64_t overruns, std::uint64_t late_samples, const DurationStats& lateness,
                           const DurationStats& period) {
  spdlog::info(
      "real-time steps: {} of {} us; start late by p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us; period "
      "p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us; {} overruns",
      steps, bus_step_ns / 1000, lateness.percentile_us(50), lateness.percentile_us(99), lateness.max_us(),
      period.percentile_us(50), period.percentile_us(99), period.max_us(), overruns);
  if (out_dir.empty()) {
    return;
  }
  nlohmann::json j;
  j["bus_step_us"] = static_cast<double>(bus_step_ns) / 1000.0;
  j["steps"] = steps;
  j["overruns"] = overruns;
  j["late_samples"] = late_samples;
  j["start_lateness_us"] = {
      {"p50", lateness.percentile_us(50)}, {"p99", lateness.percentile_us(99)}, {"max", lateness.max_us()}};
  j["period_us"] = {{"p1", period.percentile_us(1)},
                    {"p50", period.percentile_us(50)},
                    {"p99", period.percentile_us(99)},
                    {"max", period.max_us()}};
  const std::filesystem::path file = std::filesystem::path(out_dir) / "plant_timing.json";
  std::ofstream out(file);
  out << j.dump(2) << "\n";
  if (!out) {
    spdlog::error("{}: cannot write", file.string());
  }
}

}  // namespace

int run_plant_node(const dds::ServiceOptions& opts) {
  const Scenario sc = load_scenario(opts.scenario_file);
  PlantCore core(Config{sc});
  const Schedule sched(sc.rates);
  // What the plant flies, read back from its core (a campaign checks each parameter it set).
  if (const std::string e = write_applied(opts.out_dir, "plant", core.applied_values()); !e.empty()) {
    spdlog::warn("applied parameters not written: {}", e);
  }

  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.domain_id), opts.profiles_file,
                                dds::participant_profile(opts, "lunar_participant"), "plant", -1, opts.security_dir});
  const std::string wprof = opts.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Writer<msg::SimClock> clock_w(participant, wprof, &waker);
  dds::Writer<msg::TruthState> truth_w(participant, wprof, &waker);
  // The bench's progress line: truth every 100 ms of wall time and at the end (not recorded).
  dds::ProgressWriter<msg::TruthState> progress_w(participant, dds::kTruthProgressTopic, &waker);
  dds::Writer<msg::TouchdownReport> touchdown_w(participant, "lunar_control_writer", &waker);
  // A restarted sensor emulator's start (lunar-imu --resume): every truth after the flight
  // computer's last command, written when its reader matches. Lockstep holds the plant within
  // one guidance period of that command, so the history needs that many bus steps (and two
  // more: the step at the command and the newest).
  dds::Writer<msg::TruthState> replay_w(participant, wprof, &waker, dds::kTruthReplayTopic);
  TruthHistory history(static_cast<std::size_t>(sc.rates.guidance_period_ns / sched.bus_step_ns()) + 2);
  std::vector<TruthHistory::Entry> replay;
  replay.reserve(history.capacity());
  int replays_served = 0;  // replay readers served (replay_w.matched_total() then)
  int truth_readers = 0;   // truth_w.matched_total() at the last replay (or at START)
  dds::Reader<msg::ThrustCommand> cmd_r(participant, rprof, &waker);
  // Real time only: the IMU's samples, to count the late ones (lockstep waits for no sensor).
  std::optional<dds::Reader<msg::ImuSample>> imu_r;
  if (opts.realtime) {
    imu_r.emplace(participant, rprof, &waker);
  }
  dds::HeartbeatPublisher heartbeat(participant, "plant", &waker);
  dds::RunControl control(participant, opts.run_id, &waker);
  dds::Lockstep lockstep(waker, shutdown, control, heartbeat, dds::Lockstep::Role::kTimeSource);

  std::uint32_t clock_seq = 0;
  std::uint32_t truth_seq = 0;
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;
  std::uint64_t late_samples = 0;  // real time: a due sample not there when its step started
  std::uint64_t errors = 0;
  const auto missing = [&]() -> std::string {
    std::string m;
    if (truth_w.matched() < 2) m += " TruthState readers (imu, monitor)";
    if (clock_w.matched() < 1) m += " SimClock readers";
    if (cmd_r.matched() < 1) m += " ThrustCommand writer (guidance)";
    if (imu_r && imu_r->matched() < 1) m += " ImuSample writer (imu)";
    if (control.matched() < 1) m += " BenchControl writer (bench)";
    return m;
  };

  const bool started = lockstep.await_start(missing);
  truth_readers = truth_w.matched_total();
  const auto publish = [&](msg::RunState state) {
    const Truth& t = core.truth();
    msg::SimClock c;
    c.header().sim_time_ns(t.t_ns);
    c.header().seq(++clock_seq);
    c.header().source("plant");
    c.step(steps);
    c.bus_step_ns(sched.bus_step_ns());
    c.state(state);
    c.lockstep(!opts.realtime);
    // The truth first: the sensors wait for it (the lockstep's critical path), the clock only
    // the recorder. (Holding a cycle's samples back to write them together was measured: it
    // cost more CPU and no speed; tests/bench/README.md.)
    msg::TruthState m = to_msg(t, sc.vehicle.name, ++truth_seq);
    history.push(truth_seq, t);
    bool ok = truth_w.write(m);
    ok = clock_w.write(c) && ok;
    if (!ok) {
      ++errors;
      spdlog::error("write refused at step {} (a reader stopped acknowledging)", steps);
    }
    progress_w.offer(m, state != msg::RUN_RUNNING);
  };

  // A new replay reader (a restarted sensor emulator): the truth it must answer first. Served
  // once its TruthState reader matched too (it makes that one first): the live truth after the
  // replay must reach it. Counted by readers ever matched, so a new one is seen even when the
  // killed one's lease ran out between two looks.
  std::int64_t last_cmd_ns = -1;
  const auto serve_replay = [&] {
    if (replay_w.matched_total() <= replays_served || truth_w.matched_total() <= truth_readers) {
      return;
    }
    replays_served = replay_w.matched_total();
    truth_readers = truth_w.matched_total();
    const bool complete = history.since(last_cmd_ns, replay);
    bool ok = true;
    for (const auto& e : replay) {
      msg::TruthState m = to_msg(e.truth, sc.vehicle.name, e.seq);
      ok = replay_w.write(m) && ok;
    }
    if (!ok || !complete) {
      ++errors;
    }
    spdlog::warn(
        "a restarted sensor emulator joined: replayed {} truth samples (seq {} to {}) after the last command "
        "at t = {} ns{}{}",
        replay.size(), replay.empty() ? 0 : replay.front().seq, replay.empty() ? 0 : replay.back().seq, last_cmd_ns,
        complete ? "" : "; the history lacks some (the replay has a gap)", ok ? "" : "; a replay write was refused");
  };

  int exit_code = kExitOk;
  if (started) {
    heartbeat.set_state(msg::PROC_RUNNING);
    spdlog::info("run started: {} mode, bus step {} ns", opts.realtime ? "real-time" : "lockstep", sched.bus_step_ns());
    Command cmd;  // engine off until guidance commands otherwise
    cmd.u_thrust_I = core.truth().q_IB * Vec3::UnitX();
    std::int64_t last_imu_ns = 0;
    std::vector<msg::ThrustCommand> cmds;
    std::vector<msg::ImuSample> imus;
    const auto drain = [&] {
      serve_replay();
      cmds.clear();
      cmd_r.take_all(cmds);
      for (const auto& c : cmds) {
        Command parsed;
        if (c.header().sim_time_ns() <= last_cmd_ns) {
          continue;
        }
        if (!to_core(c, parsed)) {
          ++errors;
          spdlog::warn("rejected ThrustCommand seq {}: non-finite field (throttle or u_thrust_I)", c.header().seq());
          last_cmd_ns = c.header().sim_time_ns();
          continue;
        }
        cmd = parsed;
        last_cmd_ns = c.header().sim_time_ns();
      }
      if (imu_r) {
        imus.clear();
        imu_r->take_all(imus);
        for (const auto& s : imus) {
          last_imu_ns = std::max(last_imu_ns, s.header().sim_time_ns());
        }
      }
    };
    const auto wall0 = std::chrono::steady_clock::now();
    struct {
      DurationStats lateness_ns;  // step start minus its deadline
      DurationStats period_ns;    // from one step's start to the next
      std::chrono::steady_clock::time_point previous_start;
    } timing;
    const auto lockstep_timeout =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(opts.lockstep_timeout_s));
    publish(msg::RUN_RUNNING);
    while (!lockstep.ended()) {
      const std::int64_t t_k = core.truth().t_ns;
      if (!opts.realtime) {
        // Lockstep: only the command of a due guidance step is waited for, before the plant
        // integrates past it; the sensors and the rest of the bus steps run ahead freely.
        if (sched.guidance_due(t_k)) {
          cmd_r.wake_from(t_k);
          // In slices, the heartbeat ticking between them: a plant waiting on a stalled flight
          // computer is alive, and the bench names the stalled one, not the plant.
          const auto wait_until = std::chrono::steady_clock::now() + lockstep_timeout;
          auto w = dds::Lockstep::Wait::kTimedOut;
          while (true) {
            const auto left =
                std::chrono::duration_cast<std::chrono::nanoseconds>(wait_until - std::chrono::steady_clock::now());
            w = lockstep.await(
                [&] {
                  drain();
                  return last_cmd_ns >= t_k;
                },
                std::clamp(left, std::chrono::nanoseconds(0), std::chrono::nanoseconds(200ms)));
            if (w != dds::Lockstep::Wait::kTimedOut || left <= std::chrono::nanoseconds(200ms)) {
              break;
            }
            heartbeat.tick(steps, overruns, errors + late_samples, t_k);
          }
          if (w == dds::Lockstep::Wait::kTimedOut) {
            const std::string who = "ThrustCommand from the flight computer (lunar-guidance or lunar-can-bridge)";
            spdlog::error("lockstep stalled at step {} (t = {} ns): no {} within {} s", steps, t_k, who,
                          opts.lockstep_timeout_s);
            heartbeat.set_state(msg::PROC_FAILED, "lockstep stalled: no " + who);
            exit_code = kExitServiceFailed;
            break;
          }
          if (w == dds::Lockstep::Wait::kEnded) {
            break;
          }
        } else if (shutdown.requested()) {
          break;
        }
      } else {
        // Real time: the next step starts on the wall clock whatever arrived.
        const auto deadline = wall0 + std::chrono::nanoseconds(t_k + sched.bus_step_ns());
        lockstep.await(
            [&] {
              drain();
              return false;
            },
            deadline - std::chrono::steady_clock::now());
        const auto started_at = std::chrono::steady_clock::now();
        if (started_at > deadline + std::chrono::nanoseconds(sched.bus_step_ns())) {
          ++overruns;
        }
        // The step's timing: how late it starts against its deadline, and its period.
        timing.lateness_ns.add((started_at - deadline).count());
        if (steps > 0) {
          timing.period_ns.add((started_at - timing.previous_start).count());
        }
        timing.previous_start = started_at;
        if ((sched.guidance_due(t_k) && last_cmd_ns < t_k) || (sched.imu_due(t_k) && last_imu_ns < t_k)) {
          ++late_samples;
        }
        if (lockstep.ended()) {
          break;
        }
      }
      core.step(t_k + sched.bus_step_ns(), cmd);
      ++steps;
      heartbeat.tick(steps, overruns, errors + late_samples, core.truth().t_ns);
      if (core.end()) {
        // The services process every input up to this instant before they leave: STOP names it.
        publish(msg::RUN_FINISHED);
        msg::TouchdownReport r = to_msg(*core.end(), core.truth().t_ns, 1);
        touchdown_w.write(r);
        spdlog::info("run ended at t = {:.3f} s after {} steps", core.end()->time_s, steps);
        break;
      }
      publish(msg::RUN_RUNNING);
    }
    if (opts.realtime) {
      write_realtime_timing(opts.out_dir, sched.bus_step_ns(), steps, overruns, late_samples, timing.lateness_ns,
                            timing.period_ns);
    }
    errors += late_samples + core.counters().rejected_commands;
    if (core.counters().throttle_limited > 0) {
      spdlog::warn("{} commands asked for a throttle outside the engine's range", core.counters().throttle_limited);
    }
  }

  if (exit_code == kExitOk) {
    heartbeat.set_state(msg::PROC_STOPPING);  // a failure keeps its state and reason to the end
  }
  // Wait for STOP, then make sure every reader has every sample before the entities go.
  while (!lockstep.ended()) {
    heartbeat.tick(steps, overruns, errors, core.truth().t_ns);
    lockstep.await([] { return false; }, 200ms);
  }
  if (const int rc = lockstep.exit_code(dds::unacknowledged(dds::kAckTimeoutS, truth_w, clock_w, touchdown_w));
      rc != kExitOk && exit_code == kExitOk) {
    exit_code = rc;
  }
  spdlog::info("plant stopped: {} steps, {} overruns, {} late samples, {} errors", steps, overruns, late_samples,
               errors);
  return exit_code;
}

}  // namespace lunar::plant
