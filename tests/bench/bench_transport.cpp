// What the DDS transport costs, measured in one invocation, interleaved round by round:
//  - the scenario through lunar-bench on the multi-process bench in lockstep (every service a
//    process, the monitor recording every sample),
//  - the same scenario in one process without DDS (--inprocess),
//  - the raw Fast DDS ping-pong between two processes (bench_dds_pingpong: the bench's samples
//    and lockstep QoS, none of its logic).
// Prints JSON: medians, the lockstep's microseconds per bus step, and the causality bound: one
// plant -> sensor -> guidance -> plant round trip (three hops of half the raw round trip each)
// per guidance cycle, spread over that cycle's bus steps.
//
// With --base-bin (and --base-profiles), each round also flies the lockstep run with another
// build (an earlier commit, say) so that before and after are measured side by side.
//
// usage: bench_transport BIN_DIR SCENARIO [--runs N] [--domain D] [--profiles XML]
//                        [--base-bin DIR [--base-profiles XML]]
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lunar/common/scenario.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json run_json(const std::string& cmd, const std::string& json_file) {
  std::remove(json_file.c_str());
  const int rc = std::system(cmd.c_str());
  std::ifstream in(json_file);
  if (rc != 0 || !in) {
    std::cerr << "bench_transport: failed (rc " << rc << "): " << cmd << "\n";
    std::exit(3);
  }
  return nlohmann::json::parse(in);
}

nlohmann::json bench_run(const std::string& bin, const std::string& scenario, const std::string& extra,
                         const std::string& out) {
  const std::string json = out + "-summary.json";
  return run_json(bin + "/lunar-bench run " + scenario + " --quiet --out " + out + " --json " + json + " " + extra +
                      " > " + out + ".stdout 2>&1",
                  json);
}

}  // namespace

int main(int argc, char** argv) {
  std::string bin;
  std::string scenario;
  int n = 3;
  int domain_id = 60;
  std::string profiles_file;
  std::string base_bin;
  std::string base_profiles_file;
  CLI::App app{"the lockstep bench against the in-process run and the raw Fast DDS round trip"};
  app.add_option("bin_dir", bin, "directory of lunar-bench, the services and bench_dds_pingpong")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("scenario", scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  app.add_option("--runs", n, "rounds (medians over them)")->check(CLI::Range(1, 100));
  app.add_option("--domain", domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", profiles_file, "Fast DDS XML profiles of the runs")->check(CLI::ExistingFile);
  app.add_option("--base-bin", base_bin, "another build's bin directory, flown in lockstep in every round too")
      ->check(CLI::ExistingDirectory);
  app.add_option("--base-profiles", base_profiles_file, "the profiles of the --base-bin runs")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  const std::string domain = std::to_string(domain_id);
  const std::string profiles = profiles_file.empty() ? "" : " --profiles " + profiles_file;
  const std::string base_profiles = base_profiles_file.empty() ? "" : " --profiles " + base_profiles_file;
  const lunar::Scenario sc = lunar::load_scenario(scenario);
  const std::string tmp = "/tmp/lunar-bench-transport-" + std::to_string(::getpid());
  std::vector<double> dds_wall, dds_rtf, inproc_wall, inproc_rtf, rtt_us, rtt_p99_us, base_wall, base_rtf;
  std::string base_digest;
  nlohmann::json last;
  std::string digest;
  for (int i = 0; i < n; ++i) {
    last = bench_run(bin, scenario, "--domain " + domain + profiles, tmp + "-dds");
    dds_wall.push_back(last["run_wall_time_s"].get<double>());
    dds_rtf.push_back(last["real_time_factor"].get<double>());
    digest = last["digest"].get<std::string>();
    if (!base_bin.empty()) {
      const auto b = bench_run(base_bin, scenario, "--domain " + domain + base_profiles, tmp + "-base");
      base_wall.push_back(b["run_wall_time_s"].get<double>());
      base_rtf.push_back(b["real_time_factor"].get<double>());
      base_digest = b["digest"].get<std::string>();
    }
    const auto ip = bench_run(bin, scenario, "--inprocess", tmp + "-inproc");
    inproc_wall.push_back(ip["wall_time_s"].get<double>());
    inproc_rtf.push_back(ip["real_time_factor"].get<double>());
    const auto pp = run_json(bin + "/bench_dds_pingpong --count 20000 --domain " + domain + profiles + " > " + tmp +
                                 "-pingpong.json 2> " + tmp + "-pingpong.stderr",
                             tmp + "-pingpong.json");
    rtt_us.push_back(pp["rtt_median_us"].get<double>());
    rtt_p99_us.push_back(pp["rtt_p99_us"].get<double>());
  }
  const double steps = last["steps"].get<double>();
  const double us_per_step = 1e6 * median(dds_wall) / steps;
  const double cycles_per_step =
      static_cast<double>(sc.rates.bus_step_ns) / static_cast<double>(sc.rates.guidance_period_ns);
  const double bound_us_per_step = 1.5 * median(rtt_us) * cycles_per_step;
  nlohmann::json j;
  j["benchmark"] = "transport";
  j["scenario"] = scenario;
  j["runs"] = n;
  j["sim_time_s"] = last["sim_time_s"];
  j["steps"] = last["steps"];
  j["digest"] = digest;
  j["lockstep_run_wall_s"] = dds_wall;
  j["lockstep_rtf"] = dds_rtf;
  j["inprocess_wall_s"] = inproc_wall;
  j["inprocess_rtf"] = inproc_rtf;
  j["pingpong_rtt_median_us"] = rtt_us;
  j["pingpong_rtt_p99_us"] = rtt_p99_us;
  j["lockstep_rtf_median"] = median(dds_rtf);
  j["inprocess_rtf_median"] = median(inproc_rtf);
  j["transport_cost_ratio"] = median(dds_wall) / median(inproc_wall);
  j["lockstep_us_per_step"] = us_per_step;
  j["inprocess_us_per_step"] = 1e6 * median(inproc_wall) / steps;
  j["pingpong_rtt_us"] = median(rtt_us);
  j["round_trip_bound_us_per_step"] = bound_us_per_step;
  j["round_trip_bound_rtf"] = static_cast<double>(sc.rates.bus_step_ns) / 1e3 / bound_us_per_step;
  j["lockstep_over_bound"] = us_per_step / bound_us_per_step;
  if (!base_bin.empty()) {
    j["base_bin"] = base_bin;
    j["base_digest"] = base_digest;
    j["base_lockstep_run_wall_s"] = base_wall;
    j["base_lockstep_rtf"] = base_rtf;
    j["base_lockstep_rtf_median"] = median(base_rtf);
    j["base_lockstep_us_per_step"] = 1e6 * median(base_wall) / steps;
    j["speedup_over_base"] = median(base_wall) / median(dds_wall);
    j["same_digest_as_base"] = base_digest == digest;
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}
