#pragma once
/// A bench spread over several hosts (the CAN adapter's, the plant's, the console's): where each
/// service runs, how the bench starts a command there, and the DDS participant profile every
/// participant of the run uses (`lunar-bench run --hosts FILE`; deploy/hosts/).

#include <map>
#include <string>
#include <vector>

namespace lunar::bench {

/// The services a hosts file may place.
inline const std::vector<std::string> kPlaceableServices = {"monitor", "plant", "imu", "guidance", "can-bridge"};

struct HostsConfig {
  std::string file;
  /// The participant profile (in the run's --profiles) of every participant, the bench's own
  /// too: one whose transport whitelists the hosts' addresses and whose initial peers are them
  /// (deploy/profiles/lunar.xml: lunar_hosts_participant).
  std::string dds_profile;
  /// Host name -> the command prefix that runs a command there (empty: the bench's own host),
  /// e.g. [ip, netns, exec, lander]. The prefix must exec the command in place, so that the pid
  /// the bench supervises and stops is the service's and its output files are the bench's to
  /// read (ssh is neither: separate machines need a remote launcher, not built yet).
  std::map<std::string, std::vector<std::string>> run;
  /// Service -> host name. A service not named runs on the bench's own host.
  std::map<std::string, std::string> host_of;

  /// The prefix of service's command line: its host's run, or none.
  std::vector<std::string> prefix_of(const std::string& service) const;
};

/// Parses a hosts file's text (file names it in errors). Throws lunar::ConfigError with one line
/// "FILE: FIELD = VALUE: BOUND" for an unknown field, service or host, a missing dds_profile, or
/// a run that is not a list of non-empty strings.
HostsConfig parse_hosts(const std::string& yaml_text, const std::string& file);
/// Reads and parses the file (ConfigError when it cannot be read).
HostsConfig load_hosts(const std::string& file);

}  // namespace lunar::bench
