#include "node/bridge_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>
#include <vector>

#include "lunar/bridge/bridge_core.hpp"
#include "lunar/common/duration_stats.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/dds/endpoints.hpp"
#include "lunar/dds/heartbeat.hpp"
#include "lunar/dds/lockstep.hpp"
#include "lunar/dds/shutdown.hpp"
#include "lunar/guidance/flight_config.hpp"
#include "lunar/guidance/msg_conversions.hpp"
#include "lunar/hil/socketcan_bus.hpp"
#include "node/candump_log.hpp"

namespace lunar::bridge {
namespace {

using namespace std::chrono_literals;

std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void stamp(msg::SampleHeader& h, std::int64_t t_ns, std::uint32_t seq) {
  h.sim_time_ns(t_ns);
  h.seq(seq);
  h.source("bridge");
}

/// Latencies of one period [ns]: percentiles at the end of it.
using LatencyWindow = DurationStats;

/// Frames received by the bus thread, handed to the main loop.
class RxQueue {
 public:
  explicit RxQueue(dds::Waker* w) : waker_(w) {}
  void push(const hil::RxFrame& f) {
    {
      std::lock_guard<std::mutex> l(m_);
      q_.push_back(f);
    }
    waker_->notify();
  }
  bool pop(hil::RxFrame& f) {
    std::lock_guard<std::mutex> l(m_);
    if (q_.empty()) {
      return false;
    }
    f = q_.front();
    q_.pop_front();
    return true;
  }
  bool empty() {
    std::lock_guard<std::mutex> l(m_);
    return q_.empty();
  }

 private:
  std::mutex m_;
  std::deque<hil::RxFrame> q_;
  dds::Waker* waker_;
};

}  // namespace

int run_bridge_node(const BridgeOptions& opts) {
  const guidance::Config flight = guidance::load_flight_config(opts.service.flight_file);
  BridgeConfig cfg;
  cfg.rates = flight.rates;
  cfg.lockstep = !opts.service.realtime;
  cfg.wire = opts.fd ? hil::WireFormat::kFd : hil::WireFormat::kClassic;
  const double lifetime_ms = opts.frame_lifetime_ms > 0.0 ? opts.frame_lifetime_ms : (cfg.lockstep ? 0.0 : 100.0);
  const double timeout_ms = opts.cycle_timeout_ms > 0.0 ? opts.cycle_timeout_ms : 0.0;
  cfg.frame_lifetime_ns = static_cast<std::int64_t>(lifetime_ms * 1e6);
  cfg.cycle_timeout_ns = static_cast<std::int64_t>(timeout_ms * 1e6);
  if (const char* e = cfg.check()) {
    throw ConfigError(opts.service.flight_file + ": " + e);
  }
  std::string error;
  hil::SocketCanOptions so;
  so.fd = opts.fd;
  so.rcvbuf_bytes = 1 << 20;  // about 1300 frames: a burst of the board never overflows it
  std::unique_ptr<hil::SocketCanBus> bus = hil::SocketCanBus::open(opts.can_interface, so, error);
  if (!bus) {
    throw ConfigError("--can " + opts.can_interface + ": " + error);
  }
  const std::filesystem::path out = opts.service.out_dir.empty() ? std::string(".") : opts.service.out_dir;
  CandumpLog candump((out / ("candump-" + opts.can_interface + ".log")).string(), opts.can_interface);
  if (!candump.ok()) {
    throw ConfigError("--out " + out.string() + ": cannot write " + candump.path());
  }

  BridgeCore core(cfg);
  dds::Waker waker;
  dds::ShutdownSignal shutdown(&waker);
  dds::Participant participant({dds::resolve_domain_id(opts.service.domain_id), opts.service.profiles_file,
                                dds::participant_profile(opts.service, "lunar_participant"), "can-bridge", -1,
                                opts.service.security_dir});
  const std::string wprof = opts.service.realtime ? "lunar_realtime_writer" : "lunar_lockstep_writer";
  const std::string rprof = opts.service.realtime ? "lunar_realtime_reader" : "lunar_lockstep_reader";
  dds::Reader<msg::ImuSample> imu_r(participant, rprof, &waker);
  dds::Reader<msg::AltimeterSample> alt_r(participant, rprof, &waker);
  dds::Reader<msg::VelocimeterSample> vel_r(participant, rprof, &waker);
  dds::Reader<msg::HandoverState> handover_r(participant, "lunar_control_reader", &waker);
  dds::Writer<msg::ThrustCommand> cmd_w(participant, wprof, &waker);
  dds::Writer<msg::NavState> nav_w(participant, wprof, &waker);
  dds::Writer<msg::GuidanceStatus> status_w(participant, wprof, &waker);
  dds::ProgressWriter<msg::GuidanceStatus> progress_w(participant, dds::kStatusProgressTopic, &waker);
  msg::GuidancePhase progress_phase = msg::PHASE_COAST;  // the progress topic's: every change goes out
  dds::Writer<msg::CanBridgeStats> stats_w(participant, "lunar_realtime_writer", &waker);
  dds::HeartbeatPublisher heartbeat(participant, "can-bridge", &waker);
  std::uint64_t errors = 0;
  // The bench's control (the lockstep protocol of lunar/dds/lockstep.hpp): operator commands go
  // to the board; after a STOP naming the run's last instant the bridge goes on until it has
  // published every cycle up to it, as lunar-guidance does.
  dds::RunControl control(participant, opts.service.run_id, &waker, [&](const msg::BenchControl& c) {
    guidance::OperatorCommand oc;
    if (guidance::to_core(c, oc) != guidance::ControlKind::kCommand) {
      ++errors;
      return;
    }
    core.on_command(oc, wall_now_ns());
  });
  dds::Lockstep lockstep(waker, shutdown, control, heartbeat, dds::Lockstep::Role::kFollower);
  bool start_given = false;

  // The bus thread: every frame with its kernel timestamp, into the main loop's queue.
  RxQueue rxq(&waker);
  std::atomic<bool> stop_rx{false};
  std::thread rx_thread([&] {
    hil::RxFrame f;
    while (!stop_rx.load()) {
      const hil::IoStatus s = bus->receive(f, 20'000'000);
      if (s == hil::IoStatus::kOk) {
        rxq.push(f);
      } else if (s != hil::IoStatus::kTimeout) {
        std::this_thread::sleep_for(5ms);  // bus off or down: counted by the bus, retried
      }
    }
  });

  std::uint64_t tx_dropped = 0;
  std::uint64_t frames_received = 0;  // every frame off the bus, usable or not (each is in the candump log)
  std::uint32_t kernel_drops = 0;
  std::int64_t last_rx_ns = 0;
  std::vector<msg::HandoverState> handovers;
  std::uint32_t cmd_seq = 0;
  std::uint32_t nav_seq = 0;
  std::uint32_t status_seq = 0;
  std::uint32_t stats_seq = 0;
  std::int64_t newest_cycle_ns = 0;
  LatencyWindow dds_to_can;
  LatencyWindow can_to_dds;
  LatencyWindow board_response;
  LatencyWindow run_dds_to_can;  // the whole run's, for the final report
  LatencyWindow run_can_to_dds;
  LatencyWindow run_board_response;
  std::vector<std::int64_t> inputs_taken;  // wall times of the DDS samples whose frames are queued
  std::uint64_t period_to_board = 0;
  std::uint64_t period_from_board = 0;
  double period_busy_s = 0.0;  // wire time of the frames of this stats period
  auto period_start = std::chrono::steady_clock::now();

  const auto send_all = [&] {
    hil::CanFrame f;
    while (core.pop_tx(f)) {
      hil::IoStatus s = bus->send(f);
      for (int retry = 0; s == hil::IoStatus::kWouldBlock && retry < 200; ++retry) {
        std::this_thread::sleep_for(50us);  // the interface's queue is full: wait for it to drain
        s = bus->send(f);
      }
      const std::int64_t now = wall_now_ns();
      if (s != hil::IoStatus::kOk) {
        ++tx_dropped;
        continue;
      }
      candump.write(now, f);
      ++period_to_board;
      period_busy_s += hil::frame_wire_time_s(f, opts.bitrate, opts.data_bitrate);
    }
    const std::int64_t now = wall_now_ns();
    for (const std::int64_t t : inputs_taken) {
      dds_to_can.add(now - t);
      run_dds_to_can.add(now - t);
    }
    inputs_taken.clear();
  };
  const auto poll_dds = [&] {
    handovers.clear();
    handover_r.take_all(handovers);
    for (const auto& h : handovers) {
      if (opts.service.run_id == 0 || h.run_id() == opts.service.run_id) {
        core.on_handover(guidance::to_core(h), wall_now_ns());
        spdlog::info("handover state (epoch t = {} ns) queued for the board", h.header().sim_time_ns());
      }
    }
    control.poll();
    if (control.started() && !start_given) {
      start_given = true;
      core.on_start();
    }
    msg::ImuSample imu;
    while (imu_r.pop(imu)) {
      const std::int64_t now = wall_now_ns();
      ImuIn s;
      s.t_ns = imu.header().sim_time_ns();
      s.dv_B_mps = imu.dv_B_mps();
      s.dtheta_B_rad = imu.dtheta_B_rad();
      s.status = imu.status();
      core.on_imu(s, now);
      inputs_taken.push_back(now);
    }
    msg::AltimeterSample alt;
    while (alt_r.pop(alt)) {
      const std::int64_t now = wall_now_ns();
      core.on_altimeter(
          AltimeterIn{alt.header().sim_time_ns(), alt.range_m(), alt.valid(), alt.contact(), alt.status()}, now);
      inputs_taken.push_back(now);
    }
    msg::VelocimeterSample vel;
    while (vel_r.pop(vel)) {
      const std::int64_t now = wall_now_ns();
      core.on_velocimeter(
          VelocimeterIn{vel.header().sim_time_ns(), vel.v_rel_B_mps(), vel.valid(), vel.beam_valid_mask()}, now);
      inputs_taken.push_back(now);
    }
  };
  const auto publish_cycles = [&] {
    BoardCycle c;
    while (core.pop_cycle(c)) {
      msg::GuidanceStatus s;
      stamp(s.header(), c.t_ns, ++status_seq);
      s.phase(guidance::to_msg(c.status.phase));
      s.altitude_m(c.status.altitude_m);
      s.speed_mps(c.status.speed_mps);
      s.alpha_deg(c.status.alpha_deg);
      s.thrust_to_mass_mps2(c.status.thrust_to_mass_mps2);
      s.thrust_scale(c.status.thrust_scale);
      s.range_to_site_m(c.status.range_to_site_m);
      s.crossing_angle_deg(c.status.crossing_angle_deg);
      s.wait_range_m(c.status.wait_range_m);
      s.time_to_go_s(c.status.time_to_go_s);
      s.predicted_gate_altitude_m(c.status.predicted_gate_altitude_m);
      s.site_lat_deg(c.status.site_lat_deg);
      s.site_lon_deg(c.status.site_lon_deg);
      s.armed(c.status.armed);
      s.descent_authorised(c.status.descent_authorised);
      s.safe_mode(c.status.safe_mode);
      s.rejected_samples(c.status.rejected_samples);
      s.imu_gaps(c.status.imu_gaps);
      s.rejected_commands(c.status.rejected_commands);
      s.altimeter_updates(c.status.altimeter_updates);
      s.velocimeter_updates(c.status.velocimeter_updates);
      s.rejected_innovations(c.status.rejected_innovations);
      s.message(c.held ? "board silent: last command held" : c.status.message);
      msg::NavState n;
      stamp(n.header(), c.t_ns, ++nav_seq);
      n.r_I_m(to_array(c.nav.r_I_m));
      n.v_I_mps(to_array(c.nav.v_I_mps));
      n.q_IB(to_array(c.nav.q_IB));
      n.mass_kg(c.nav.mass_kg);
      n.altitude_m(c.nav.altitude_m);
      n.cov_rv(c.nav.cov_rv);
      n.initialised(c.nav.initialised);
      msg::ThrustCommand t;
      stamp(t.header(), c.t_ns, ++cmd_seq);
      t.engine_on(c.engine_on);
      t.mode(msg::THRUST_THROTTLE);
      t.throttle(c.throttle);
      t.thrust_N(c.throttle * flight.vehicle.max_thrust_N);
      t.u_thrust_I(c.u_thrust_I);
      // The command first: it is what the plant waits for.
      bool ok = cmd_w.write(t);
      ok = status_w.write(s) && ok;
      ok = nav_w.write(n) && ok;
      if (!ok) {
        ++errors;
      }
      progress_w.offer(s, std::exchange(progress_phase, s.phase()) != s.phase());
      const std::int64_t now = wall_now_ns();
      if (!c.held) {
        can_to_dds.add(now - c.rx_wall_ns);
        board_response.add(c.rx_wall_ns - c.sync_sent_wall_ns);
        run_can_to_dds.add(now - c.rx_wall_ns);
        run_board_response.add(c.rx_wall_ns - c.sync_sent_wall_ns);
      }
      newest_cycle_ns = c.t_ns;
    }
  };
  const auto publish_stats = [&](bool force) {
    const auto now_s = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now_s - period_start).count();
    if (!force && dt < 1.0) {
      return;
    }
    const BridgeCounters& k = core.counters();
    const hil::E2eCounters e = core.receiver().total();
    const hil::BusCounters b = bus->counters();
    msg::CanBridgeStats st;
    stamp(st.header(), newest_cycle_ns, ++stats_seq);
    st.can_interface(opts.can_interface.substr(0, 15));
    st.board_state(static_cast<std::uint32_t>(core.board_state()));
    st.heartbeat_age_ms(core.board_seen() ? (wall_now_ns() - core.last_heartbeat_wall_ns()) / 1'000'000 : -1);
    st.frames_to_board(k.frames_to_board);
    st.frames_from_board(k.frames_from_board);
    st.to_board_fps(dt > 0 ? static_cast<double>(period_to_board) / dt : 0.0);
    st.from_board_fps(dt > 0 ? static_cast<double>(period_from_board) / dt : 0.0);
    st.bus_load(dt > 0 ? period_busy_s / dt : 0.0);
    msg::E2eCounts ec;
    ec.ok(e.ok);
    ec.ok_some_lost(e.ok_some_lost);
    ec.lost(e.lost);
    ec.repeated(e.repeated);
    ec.wrong_sequence(e.wrong_sequence);
    ec.crc_error(e.crc_error);
    ec.wrong_length(e.wrong_length);
    ec.timeouts(e.timeouts);
    ec.unknown_ids(core.receiver().unknown_ids());
    st.e2e(ec);
    st.board_rx_ok(core.board_diag().rx_ok);
    st.board_crc_errors(core.board_diag().crc_errors);
    st.board_sequence_errors(core.board_diag().sequence_errors);
    st.cycles_sent(k.cycles_sent);
    st.cycles_published(k.cycles_published);
    st.cycles_held(k.cycles_held);
    st.cycles_incomplete(k.cycles_incomplete);
    st.stale_dropped(k.stale_dropped);
    st.late_dropped(k.late_dropped);
    st.decode_errors(k.decode_errors);
    st.encode_errors(k.encode_errors);
    st.imu_saturated(k.imu_saturated);
    st.tx_dropped(tx_dropped + b.tx_dropped);
    st.kernel_drops(kernel_drops);
    st.last_rx_time_ns(last_rx_ns);
    st.dds_to_can_p50_us(dds_to_can.percentile_us(50));
    st.dds_to_can_p99_us(dds_to_can.percentile_us(99));
    st.can_to_dds_p50_us(can_to_dds.percentile_us(50));
    st.can_to_dds_p99_us(can_to_dds.percentile_us(99));
    st.board_response_p50_us(board_response.percentile_us(50));
    st.board_response_p99_us(board_response.percentile_us(99));
    st.bus_state(static_cast<std::uint32_t>(b.state));
    st.bus_off_events(b.bus_off_events);
    stats_w.write(st);
    if (force) {
      spdlog::info(
          "bridge stats: to board {} frames, from board {} frames; cycles {} sent, {} published, {} held, {} "
          "incomplete; E2E ok {}, lost {}, repeated {}, wrong sequence {}, CRC {}, timeouts {}, unknown ids {}; stale "
          "{}, late {}; DDS->CAN p50 {:.0f} us p99 {:.0f} us; CAN->DDS p50 {:.0f} us p99 {:.0f} us; board response "
          "p50 {:.0f} us p99 {:.0f} us",
          k.frames_to_board, k.frames_from_board, k.cycles_sent, k.cycles_published, k.cycles_held, k.cycles_incomplete,
          e.ok + e.ok_some_lost, e.lost, e.repeated, e.wrong_sequence, e.crc_error, e.timeouts,
          core.receiver().unknown_ids(), k.stale_dropped, k.late_dropped, st.dds_to_can_p50_us(),
          st.dds_to_can_p99_us(), st.can_to_dds_p50_us(), st.can_to_dds_p99_us(), st.board_response_p50_us(),
          st.board_response_p99_us());
    }
    dds_to_can.clear();
    can_to_dds.clear();
    board_response.clear();
    period_to_board = 0;
    period_from_board = 0;
    period_busy_s = 0.0;
    period_start = now_s;
  };
  const auto missing = [&]() -> std::string {
    std::string m;
    if (imu_r.matched() < 1) m += " ImuSample writer (imu)";
    if (alt_r.matched() < 1) m += " AltimeterSample writer (imu)";
    if (vel_r.matched() < 1) m += " VelocimeterSample writer (imu)";
    if (cmd_w.matched() < 2) m += " ThrustCommand readers (plant, monitor)";
    if (nav_w.matched() < 1) m += " NavState reader (monitor)";
    if (status_w.matched() < 1) m += " GuidanceStatus reader (monitor)";
    if (control.matched() < 1) m += " BenchControl writer (bench)";
    if (handover_r.matched() < 1) m += " HandoverState writer (bench)";
    if (!core.board_alive(wall_now_ns())) {
      m += " the board's heartbeat (CAN id 0x100) on " + opts.can_interface;
    }
    return m;
  };

  spdlog::info("bridge on {} ({}), {}", opts.can_interface, opts.fd ? "CAN FD" : "classic CAN",
               cfg.lockstep ? "lockstep" : "real time");
  // Done up to just before the next cycle: every cycle up to the run's end is out once the next
  // one would come after it.
  const auto done_ns = [&]() -> std::int64_t {
    return core.counters().cycles_published == 0 ? -1 : newest_cycle_ns + flight.rates.guidance_period_ns - 1;
  };
  while (!lockstep.finished(done_ns())) {
    waker.wait_for(
        [&] {
          return shutdown.requested() || !rxq.empty() || imu_r.queued() > 0 || alt_r.queued() > 0 ||
                 vel_r.queued() > 0 || control.queued() > 0 || handover_r.queued() > 0;
        },
        10ms);
    poll_dds();
    hil::RxFrame f;
    while (rxq.pop(f)) {
      const std::int64_t now = wall_now_ns();
      candump.write(f.rx_time_ns, f.frame);
      ++frames_received;
      kernel_drops = f.kernel_drops;
      last_rx_ns = f.rx_time_ns;
      ++period_from_board;
      period_busy_s += hil::frame_wire_time_s(f.frame, opts.bitrate, opts.data_bitrate);
      core.on_frame(f.frame, f.rx_time_ns, now);
    }
    core.tick(wall_now_ns());
    send_all();
    publish_cycles();
    if (heartbeat.state() == msg::PROC_STARTING || heartbeat.state() == msg::PROC_READY) {
      const std::string m = missing();
      heartbeat.set_state(m.empty() ? msg::PROC_READY : msg::PROC_STARTING, m.empty() ? "" : "waiting for" + m);
    }
    if (heartbeat.state() == msg::PROC_READY && core.counters().cycles_sent > 0) {
      heartbeat.set_state(msg::PROC_RUNNING);
    }
    if (const auto w = core.waiting_for(); heartbeat.state() == msg::PROC_RUNNING && !core.board_alive(wall_now_ns())) {
      // (the bench names a silent board from this; lockstep waits for it as long as it takes)
      heartbeat.set_state(msg::PROC_RUNNING, "board heartbeat lost on " + opts.can_interface +
                                                 (w ? " waiting for cycle t = " + std::to_string(*w) + " ns" : ""));
    }
    heartbeat.tick(core.counters().cycles_published, core.counters().cycles_held, errors, newest_cycle_ns);
    publish_stats(false);
    candump.flush_if_due();
  }
  heartbeat.set_state(msg::PROC_STOPPING);
  publish_stats(true);
  {
    const BridgeCounters& k = core.counters();
    const hil::BusCounters b = bus->counters();
    nlohmann::json j;
    j["interface"] = opts.can_interface;
    j["wire_format"] = hil::wire_format_name(cfg.wire);
    j["frames_to_board"] = k.frames_to_board;
    j["frames_from_board"] = k.frames_from_board;
    j["frames_received"] = frames_received;
    j["cycles_sent"] = k.cycles_sent;
    j["cycles_published"] = k.cycles_published;
    j["cycles_held"] = k.cycles_held;
    j["cycles_incomplete"] = k.cycles_incomplete;
    j["stale_dropped"] = k.stale_dropped;
    j["late_dropped"] = k.late_dropped;
    j["decode_errors"] = k.decode_errors;
    j["encode_errors"] = k.encode_errors;
    j["imu_saturated"] = k.imu_saturated;
    j["untimed_samples"] = k.untimed_samples;
    j["handover_frames"] = k.handovers_sent;
    j["command_frames"] = k.commands_sent;
    j["board_lost"] = k.board_lost;
    j["tx_dropped"] = tx_dropped + b.tx_dropped;
    j["kernel_drops"] = b.kernel_drops;
    j["bus_off_events"] = b.bus_off_events;
    j["candump_lines"] = candump.lines();
    j["frame_lifetime_ms"] = lifetime_ms;
    j["cycle_timeout_ms"] = timeout_ms;
    j["dds_to_can_us"] = {{"p50", run_dds_to_can.percentile_us(50)}, {"p99", run_dds_to_can.percentile_us(99)}};
    j["can_to_dds_us"] = {{"p50", run_can_to_dds.percentile_us(50)}, {"p99", run_can_to_dds.percentile_us(99)}};
    j["board_response_us"] = {{"p50", run_board_response.percentile_us(50)},
                              {"p99", run_board_response.percentile_us(99)}};
    nlohmann::json e2e = nlohmann::json::object();
    for (const hil::MsgId id : hil::kAllMessages) {
      const hil::E2eCounters& c = core.receiver().counters(id);
      if (c.ok + c.ok_some_lost + c.repeated + c.wrong_sequence + c.crc_error + c.wrong_length + c.timeouts == 0) {
        continue;
      }
      e2e[hil::message_name(id)] = {{"ok", c.ok},
                                    {"ok_some_lost", c.ok_some_lost},
                                    {"lost", c.lost},
                                    {"repeated", c.repeated},
                                    {"wrong_sequence", c.wrong_sequence},
                                    {"crc_error", c.crc_error},
                                    {"wrong_length", c.wrong_length},
                                    {"timeouts", c.timeouts}};
    }
    j["e2e"] = e2e;
    j["unknown_ids"] = core.receiver().unknown_ids();
    std::ofstream(out / "can-bridge-stats.json") << j.dump(2) << "\n";
  }
  stop_rx.store(true);
  rx_thread.join();
  candump.close();
  stats_w.wait_for_acks(2.0);  // best effort: statistics, not part of the record
  const int rc = lockstep.exit_code(dds::unacknowledged(dds::kAckTimeoutS, cmd_w, nav_w, status_w));
  spdlog::info("bridge stopped: {} cycles published, {} errors", core.counters().cycles_published, errors);
  return rc;
}

}  // namespace lunar::bridge
