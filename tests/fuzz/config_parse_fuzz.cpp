// libFuzzer target: the parsers of the bench's four input files on arbitrary text, the first byte
// choosing which (modulo 4): the scenario (lunar::parse_scenario), the flight configuration
// (lunar::guidance::parse_flight_config, its base: files from deploy/flight) and the campaign
// (lunar::bench::parse_campaign, its base scenarios from deploy/, every run planned: at most
// kFuzzMaxRuns of them, so that every input ends in well under a second; the shipped Monte Carlo
// campaigns of 1000 runs took 3.5 s each here, beyond libFuzzer's -timeout on a loaded CI machine,
// and a campaign over the bound is one more ConfigError path), and the hosts file
// (lunar::bench::parse_hosts, lunar-bench run --hosts).
//
// Besides the sanitizers (ASan, UBSan: any report is a crash), what must hold for bad input:
//  - the parser returns, or throws lunar::ConfigError and nothing else (yaml-cpp's exceptions, a
//    std::out_of_range, a bad_alloc from a size taken from the file are all crashes here);
//  - the error is one line that starts with the name of the file at fault: this one, or a file it
//    names (a flight file's base, a campaign's base scenario), "/...yaml: ".
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "lunar/bench/campaign.hpp"
#include "lunar/bench/hosts.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/guidance/flight_config.hpp"

namespace {

constexpr int kFuzzMaxRuns = 64;

[[noreturn]] void broken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "config_parse_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const int which = data[0] % 4;
  // named as if in deploy/flight (a flight file's base resolves there) and deploy/campaigns
  const std::string file = std::string(which == 1 ? LUNAR_FUZZ_FLIGHT_DIR : LUNAR_FUZZ_CAMPAIGN_DIR) + "/fuzz.yaml";
  try {
    if (which == 0) {
      (void)lunar::parse_scenario(text, file);
    } else if (which == 1) {
      (void)lunar::guidance::parse_flight_config(text, file);
    } else if (which == 2) {
      (void)lunar::bench::parse_campaign(text, file, LUNAR_FUZZ_CAMPAIGN_DIR, nullptr, kFuzzMaxRuns);
    } else {
      (void)lunar::bench::parse_hosts(text, file);
    }
  } catch (const lunar::ConfigError& e) {
    const std::string m = e.what();
    const std::size_t colon = m.find(".yaml: ");
    if (m.rfind('/', 0) != 0 || colon == std::string::npos || m.substr(0, colon).find(": ") != std::string::npos) {
      broken("an error that does not start with the name of a file", m);
    }
    if (m.find('\n') != std::string::npos || m.find('\r') != std::string::npos) {
      broken("an error of more than one line", m);
    }
  }
  return 0;
}
