// The bench in real time: the plant's step timing over a whole flight at a 200 Hz and a 1 kHz
// bus (5 ms and 1 ms bus steps; the scenario's other rates unchanged), each on the full
// multi-process bench with --realtime. For each rate: how late each step started against its
// deadline (p50, p99, max), the step period (p1, p50, p99, max), overruns (a step more than one
// period late) and late samples (a due answer missing at its step), from the plant's
// OUT/plant_timing.json. Prints JSON.
//
// usage: bench_realtime BIN_DIR SCENARIO [--domain D] [--profiles XML] [--bus-ms 5,1]
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::string bin;
  std::string scenario;
  int domain_id = 61;
  std::string profiles_file;
  std::vector<int> bus_ms{5, 1};
  CLI::App app{"the plant's real-time step timing on the multi-process bench, at 200 Hz and 1 kHz"};
  app.add_option("bin_dir", bin, "directory of lunar-bench and the services")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("scenario", scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  app.add_option("--domain", domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", profiles_file, "Fast DDS XML profiles")->check(CLI::ExistingFile);
  app.add_option("--bus-ms", bus_ms, "bus steps to fly [ms]")->delimiter(',')->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);

  const fs::path tmp = fs::temp_directory_path() / ("lunar-bench-realtime-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  nlohmann::json j;
  j["benchmark"] = "realtime";
  j["scenario"] = scenario;
  nlohmann::json runs = nlohmann::json::array();
  for (const int ms : bus_ms) {
    // The scenario at this bus step; its flight configuration by absolute path.
    YAML::Node sc = YAML::LoadFile(scenario);
    sc["rates"]["bus_step_ms"] = ms;
    const fs::path flight(sc["flight"].as<std::string>());
    if (flight.is_relative()) {
      sc["flight"] = fs::absolute(fs::path(scenario).parent_path() / flight).lexically_normal().string();
    }
    const fs::path file = tmp / ("scenario-" + std::to_string(ms) + "ms.yaml");
    std::ofstream(file) << sc << "\n";
    const fs::path out = tmp / ("run-" + std::to_string(ms) + "ms");
    const std::string cmd = bin + "/lunar-bench run " + file.string() + " --realtime --quiet --domain " +
                            std::to_string(domain_id) + (profiles_file.empty() ? "" : " --profiles " + profiles_file) +
                            " --out " + out.string() + " --json " + (out / "summary-run.json").string() + " > " +
                            (tmp / "stdout.txt").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream timing(out / "plant_timing.json");
    std::ifstream summary(out / "summary-run.json");
    if (!timing || !summary) {
      std::cerr << "bench_realtime: the " << ms << " ms run failed (rc " << rc << "): " << cmd << "\n";
      return 3;
    }
    nlohmann::json r = nlohmann::json::parse(timing);
    const nlohmann::json s = nlohmann::json::parse(summary);
    r["rate_hz"] = 1000 / ms;
    r["verdict"] = s["verdict"];
    r["sim_time_s"] = s["sim_time_s"];
    r["real_time_factor"] = s["real_time_factor"];
    r["exit_code"] = rc;
    runs.push_back(r);
  }
  j["runs"] = runs;
  std::cout << j.dump(2) << "\n";
  fs::remove_all(tmp);
  return 0;
}
