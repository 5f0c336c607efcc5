// What the DDS transport costs: runs one scenario through lunar-bench (multi-process, lockstep)
// and in one process without DDS (--inprocess), side by side, N times each, and prints JSON with
// the medians and their ratio.
//
// usage: bench_transport BIN_DIR SCENARIO [N=3] [DOMAIN=60]
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json run(const std::string& bin, const std::string& scenario, const std::string& extra, const std::string& out) {
  const std::string json = out + "/summary-run.json";
  const std::string cmd = bin + "/lunar-bench run " + scenario + " --quiet --out " + out + " --json " + json + " " + extra +
                          " > " + out + ".stdout 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(json);
  if (!in) {
    std::cerr << "run failed (rc " << rc << "): " << cmd << "\n";
    std::exit(3);
  }
  return nlohmann::json::parse(in);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_transport BIN_DIR SCENARIO [N=3] [DOMAIN=60]\n";
    return 2;
  }
  const std::string bin = argv[1];
  const std::string scenario = argv[2];
  const int n = argc > 3 ? std::atoi(argv[3]) : 3;
  const std::string domain = argc > 4 ? argv[4] : "60";
  std::vector<double> dds_wall;
  std::vector<double> dds_rtf;
  std::vector<double> inproc_wall;
  nlohmann::json last;
  for (int i = 0; i < n; ++i) {
    last = run(bin, scenario, "--domain " + domain, "/tmp/lunar-bench-transport-dds");
    dds_wall.push_back(last["wall_time_s"].get<double>());
    dds_rtf.push_back(last["real_time_factor"].get<double>());
    const auto ip = run(bin, scenario, "--inprocess", "/tmp/lunar-bench-transport-inproc");
    inproc_wall.push_back(ip["wall_time_s"].get<double>());
  }
  nlohmann::json j;
  j["benchmark"] = "transport";
  j["scenario"] = scenario;
  j["runs"] = n;
  j["sim_time_s"] = last["sim_time_s"];
  j["steps"] = last["steps"];
  j["lockstep_wall_s"] = dds_wall;
  j["lockstep_rtf"] = dds_rtf;
  j["inprocess_wall_s"] = inproc_wall;
  j["lockstep_wall_median_s"] = median(dds_wall);
  j["lockstep_rtf_median"] = median(dds_rtf);
  j["inprocess_wall_median_s"] = median(inproc_wall);
  j["transport_cost_ratio"] = median(dds_wall) / median(inproc_wall);
  j["lockstep_us_per_step"] = 1e6 * median(dds_wall) / last["steps"].get<double>();
  std::cout << j.dump(2) << "\n";
  return 0;
}
