// Benchmark of the bridge's receive path on a real SocketCAN interface: the highest sustained
// frame rate without loss. A sender paces 8-byte frames (or 12-byte FD frames with --fd) at a
// target rate on one socket; a receiver thread on a second socket of the same interface, opened
// as lunar-can-bridge opens its own (SocketCanBus, 1 MiB receive buffer, kernel timestamps,
// SO_RXQ_OVFL), takes them as the bridge's receive thread does. The rate doubles from --from
// frames/s until frames are lost (or --max); each step lasts --seconds. A frame is lost when it
// never arrived; the kernel's drop counter says whether the socket's queue overflowed.
// The bus has no CAN on this host's kernel: run it in the VM (deploy/vm/run-vm-test.sh --cmd
// 'build/bin/bench_can_rate --can vcan0'). Prints JSON.
#include <time.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "lunar/hil/socketcan_bus.hpp"

namespace {

using lunar::hil::CanFrame;
using lunar::hil::IoStatus;
using lunar::hil::RxFrame;
using lunar::hil::SocketCanBus;
using lunar::hil::SocketCanOptions;

constexpr std::uint32_t kBenchId = 0x7A0;  // not an id of the message set

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

struct Step {
  double target_fps = 0;
  double achieved_fps = 0;  ///< frames handed to the kernel per second of the step
  std::uint64_t sent = 0;
  std::uint64_t send_blocked = 0;  ///< sends retried because the transmit queue was full
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;
  std::uint32_t kernel_drops = 0;  ///< SO_RXQ_OVFL growth during the step
};

}  // namespace

int main(int argc, char** argv) {
  std::string iface;
  bool fd = false;
  double seconds = 1.0;
  double from_fps = 1000.0;
  double max_fps = 512000.0;
  CLI::App app("bench_can_rate: the highest frame rate a SocketCAN receiver of the bridge takes without loss");
  app.add_option("--can", iface, "SocketCAN interface (vcan0 in the VM)")->required();
  app.add_flag("--fd", fd, "12-byte CAN FD frames with bit-rate switch (the FD variant's frames)");
  app.add_option("--seconds", seconds, "length of each step [s]")->check(CLI::Range(0.1, 60.0));
  app.add_option("--from", from_fps, "first target rate [frames/s]")->check(CLI::Range(10.0, 1e7));
  app.add_option("--max", max_fps, "last target rate [frames/s]")->check(CLI::Range(10.0, 1e7));
  CLI11_PARSE(app, argc, argv);

  SocketCanOptions so;
  so.fd = fd;
  std::string error;
  auto tx = SocketCanBus::open(iface, so, error);
  if (!tx) {
    std::cerr << "bench_can_rate: --can " << iface << ": " << error << "\n";
    return 2;
  }
  so.rcvbuf_bytes = 1 << 20;  // as lunar-can-bridge
  auto rx = SocketCanBus::open(iface, so, error);
  if (!rx) {
    std::cerr << "bench_can_rate: --can " << iface << ": " << error << "\n";
    return 2;
  }

  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> out_of_order{0};
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    RxFrame f;
    std::uint64_t expect = 0;
    while (!stop.load()) {
      if (rx->receive(f, 20'000'000) != IoStatus::kOk || f.frame.id != kBenchId) {
        continue;
      }
      std::uint64_t seq = 0;
      for (int i = 0; i < 8; ++i) {
        seq |= static_cast<std::uint64_t>(f.frame.data[static_cast<std::size_t>(i)]) << (8 * i);
      }
      if (seq != expect) {
        out_of_order.fetch_add(1);
      }
      expect = seq + 1;
      received.fetch_add(1);
    }
  });

  nlohmann::json steps = nlohmann::json::array();
  double highest_lossless = 0.0;
  std::uint64_t seq = 0;
  for (double rate = from_fps; rate <= max_fps; rate *= 2.0) {
    Step s;
    s.target_fps = rate;
    const std::uint64_t n = static_cast<std::uint64_t>(rate * seconds);
    const std::uint64_t received0 = received.load();
    const std::uint64_t ooo0 = out_of_order.load();
    const std::uint32_t drops0 = rx->counters().kernel_drops;
    const std::int64_t t0 = mono_ns();
    const double period_ns = 1e9 / rate;
    CanFrame f;
    f.id = kBenchId;
    f.len = fd ? 12 : 8;
    f.flags = fd ? (CanFrame::kFd | CanFrame::kBrs) : 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::int64_t due = t0 + static_cast<std::int64_t>(static_cast<double>(i) * period_ns);
      if (mono_ns() < due - 20'000) {
        sleep_until_ns(due);
      }
      for (int b = 0; b < 8; ++b) {
        f.data[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(seq >> (8 * b));
      }
      IoStatus st = tx->send(f);
      while (st == IoStatus::kWouldBlock) {
        ++s.send_blocked;
        std::this_thread::sleep_for(std::chrono::microseconds(20));
        st = tx->send(f);
      }
      if (st != IoStatus::kOk) {
        std::cerr << "bench_can_rate: send failed: " << lunar::hil::to_string(st) << "\n";
        stop = true;
        reader.join();
        return 1;
      }
      ++seq;
      ++s.sent;
    }
    const double took_s = static_cast<double>(mono_ns() - t0) / 1e9;
    s.achieved_fps = static_cast<double>(s.sent) / took_s;
    // Let the receiver drain: until nothing more arrives for 200 ms.
    std::uint64_t last = received.load();
    for (int quiet = 0; quiet < 10;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const std::uint64_t now = received.load();
      quiet = now == last ? quiet + 1 : 0;
      last = now;
    }
    s.received = received.load() - received0;
    s.out_of_order = out_of_order.load() - ooo0;
    s.kernel_drops = rx->counters().kernel_drops - drops0;
    const bool lossless = s.received == s.sent && s.kernel_drops == 0;
    // "Sustained" means the sender kept the pace too (within 5 %): past that, the host is the limit.
    const bool paced = s.achieved_fps >= 0.95 * s.target_fps;
    steps.push_back({{"target_fps", s.target_fps},
                     {"achieved_fps", s.achieved_fps},
                     {"sent", s.sent},
                     {"send_blocked", s.send_blocked},
                     {"received", s.received},
                     {"lost", s.sent - s.received},
                     {"out_of_order", s.out_of_order},
                     {"kernel_drops", s.kernel_drops},
                     {"lossless", lossless},
                     {"paced", paced}});
    std::fprintf(stderr, "bench_can_rate: target %.0f/s achieved %.0f/s sent %llu received %llu kernel drops %u\n",
                 s.target_fps, s.achieved_fps, static_cast<unsigned long long>(s.sent),
                 static_cast<unsigned long long>(s.received), s.kernel_drops);
    if (!lossless) {
      break;
    }
    highest_lossless = s.achieved_fps;
    if (!paced) {
      break;  // the sender cannot go faster: the receiver was not the limit
    }
  }
  stop = true;
  reader.join();
  const nlohmann::json out = {{"benchmark", "can_rate"},
                              {"iface", iface},
                              {"format", fd ? "CAN FD 12 bytes BRS" : "classic 8 bytes"},
                              {"seconds_per_step", seconds},
                              {"receive_buffer_bytes", rx->rcvbuf_bytes()},
                              {"steps", steps},
                              {"highest_lossless_fps", highest_lossless}};
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}
