#include "lunar/bench/hosts.hpp"

#include <algorithm>

#include "lunar/common/errors.hpp"
#include "lunar/common/yaml_fields.hpp"

namespace lunar::bench {

std::vector<std::string> HostsConfig::prefix_of(const std::string& service) const {
  const auto h = host_of.find(service);
  if (h == host_of.end()) {
    return {};
  }
  return run.at(h->second);
}

HostsConfig parse_hosts(const std::string& yaml_text, const std::string& file) {
  return yaml::guarded(file, [&] {
    const YAML::Node root = yaml::load_text(yaml_text, file);
    yaml::Section top(root, file, "");
    HostsConfig c;
    c.file = file;
    c.dds_profile = top.text("dds_profile", "");
    if (c.dds_profile.empty()) {
      top.fail("dds_profile", "<none>",
               "must name the participant profile of the hosts (deploy/profiles/lunar.xml: lunar_hosts_participant)");
    }
    const YAML::Node hosts = root["hosts"];
    top.mark("hosts");
    if (!hosts || !hosts.IsMap() || hosts.size() == 0) {
      top.fail("hosts",
               !hosts ? "<none>" : (hosts.IsScalar() ? hosts.Scalar() : (hosts.IsSequence() ? "<a list>" : "{}")),
               "must be a mapping of host names to {run: [command prefix]}");
    }
    yaml::Section hosts_section(hosts, file, "hosts");
    for (const auto& kv : hosts) {
      const std::string name = kv.first.as<std::string>();
      if (!yaml::valid_name(name, 64)) {
        top.fail("hosts." + name, name, "a host's name: letters, digits, '_', '.', '-', at most 64 characters");
      }
      if (c.run.count(name) > 0) {
        top.fail("hosts." + name, name, "named twice");
      }
      hosts_section.mark(name);
      const YAML::Node spec = kv.second;  // const: a look-up never turns a null into a mapping
      yaml::Section host(spec, file, "hosts." + name);
      host.mark("run");
      host.finish();
      const YAML::Node run = spec["run"];
      const std::string field = "hosts." + name + ".run";
      if (!run || !run.IsSequence()) {
        top.fail(field, run && run.IsScalar() ? run.Scalar() : "<none>",
                 "must be a list: the command prefix that runs a command on the host ([] on the bench's own)");
      }
      std::vector<std::string> prefix;
      for (const auto& word : run) {
        if (!word.IsScalar() || word.Scalar().empty()) {
          top.fail(field, word.IsScalar() ? "\"\"" : "<not a string>", "every word must be a non-empty string");
        }
        prefix.push_back(word.Scalar());
      }
      c.run[name] = prefix;
    }
    hosts_section.finish();
    yaml::Section services = top.sub("services");
    const YAML::Node placed = root["services"];
    if (placed) {
      for (const auto& kv : placed) {
        const std::string service = kv.first.as<std::string>();
        const std::string field = "services." + service;
        if (std::find(kPlaceableServices.begin(), kPlaceableServices.end(), service) == kPlaceableServices.end()) {
          top.fail(field, kv.second.IsScalar() ? kv.second.Scalar() : "...",
                   "unknown service (monitor, plant, imu, guidance, can-bridge)");
        }
        if (c.host_of.count(service) > 0) {
          top.fail(field, kv.second.IsScalar() ? kv.second.Scalar() : "...", "placed twice");
        }
        if (!kv.second.IsScalar()) {
          top.fail(field, "<not a scalar>", "must be the name of one of the hosts");
        }
        const std::string host = kv.second.Scalar();
        services.mark(service);
        if (c.run.count(host) == 0) {
          top.fail(field, host, "must be one of the hosts");
        }
        c.host_of[service] = host;
      }
    }
    services.finish();
    top.finish();
    return c;
  });
}

HostsConfig load_hosts(const std::string& file) {
  return parse_hosts(yaml::read_file(file, "hosts file (--hosts)"), file);
}

}  // namespace lunar::bench
