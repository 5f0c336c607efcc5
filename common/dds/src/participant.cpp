#include "lunar/dds/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fstream>

#include "lunar/common/errors.hpp"

namespace lunar::dds {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastrtps::types::ReturnCode_t;

std::string default_profiles_file() {
  if (const char* env = std::getenv("LUNAR_DDS_PROFILES"); env != nullptr && *env != '\0') {
    return env;
  }
  return std::string(LUNAR_SOURCE_DIR) + "/deploy/profiles/lunar.xml";
}

std::string security_script() {
  return std::string(LUNAR_SOURCE_DIR) + "/deploy/security/make-security.sh";
}

int resolve_domain_id(int cli_value) {
  int id = cli_value;
  std::string from = "--domain";
  if (id < 0) {
    const char* env = std::getenv("LUNAR_DOMAIN");
    if (env == nullptr || *env == '\0') {
      return 0;
    }
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end == env || *end != '\0') {
      throw ConfigError(std::string("LUNAR_DOMAIN = ") + env + ": must be an integer in [0, 232]");
    }
    id = static_cast<int>(v);
    from = "LUNAR_DOMAIN";
  }
  if (id < 0 || id > 232) {
    throw ConfigError(from + " = " + std::to_string(id) + ": must be an integer in [0, 232]");
  }
  return id;
}

std::vector<std::string> security_files(const std::string& dir, const std::string& identity) {
  const std::string d = dir.empty() || dir.back() == '/' ? dir : dir + "/";
  return {d + "identity_ca.pem",    d + identity + ".pem", d + identity + ".key",
          d + "permissions_ca.pem", d + "governance.p7s",  d + "permissions-" + identity + ".p7s"};
}

std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                     const std::string& identity) {
  const std::vector<std::string> f = security_files(dir, identity);
  for (const auto& file : f) {
    if (!std::ifstream(file)) {
      throw ConfigError("--secure " + dir + ": " + file + ": cannot read the file (deploy/security/make-security.sh " +
                        dir + " makes it)");
    }
  }
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  // Fast DDS takes file URIs: "file://" and then the path.
  return {{"dds.sec.auth.plugin", "builtin.PKI-DH"},
          {auth + "identity_ca", "file://" + f[0]},
          {auth + "identity_certificate", "file://" + f[1]},
          {auth + "private_key", "file://" + f[2]},
          {"dds.sec.access.plugin", "builtin.Access-Permissions"},
          {access + "permissions_ca", "file://" + f[3]},
          {access + "governance", "file://" + f[4]},
          {access + "permissions", "file://" + f[5]},
          {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
}

Participant::Participant(const ParticipantOptions& opts) : name_(opts.name) {
  auto* factory = DomainParticipantFactory::get_instance();
  // The profiles are the user's input (--profiles, $LUNAR_DDS_PROFILES): a file that is not there
  // or not Fast DDS XML is a ConfigError (exit 2), not a middleware failure.
  if (!std::ifstream(opts.profiles_file)) {
    throw ConfigError("DDS profiles " + (opts.profiles_file.empty() ? std::string("<none>") : opts.profiles_file) +
                      ": cannot read the file (--profiles or $LUNAR_DDS_PROFILES)");
  }
  if (factory->load_XML_profiles_file(opts.profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw ConfigError("DDS profiles " + opts.profiles_file + ": not a Fast DDS XML profiles file");
  }
  // The profile's QoS with the process's name announced in discovery (tools and tests tell the
  // participants apart by it).
  eprosima::fastdds::dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(opts.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw ConfigError("DDS profiles " + opts.profiles_file + ": no participant profile " + opts.profile);
  }
  qos.name(opts.name);
  if (opts.participant_id >= 0) {
    qos.wire_protocol().participant_id = opts.participant_id;
  }
  const std::string identity = opts.identity.empty() ? opts.name : opts.identity;
  if (!opts.security_dir.empty()) {
    for (auto& [k, v] : security_properties(opts.security_dir, identity)) {
      qos.properties().properties().emplace_back(k, v);
    }
  }
  participant_ = factory->create_participant(opts.domain_id, qos);
  if (participant_ == nullptr) {
    throw DdsError("cannot create participant with profile " + opts.profile + " on domain " +
                   std::to_string(opts.domain_id) +
                   (opts.security_dir.empty() ? std::string()
                                              : " secured as " + identity + " from " + opts.security_dir +
                                                    " (a certificate, key or signed document Fast DDS refused: "
                                                    "its log above says which)"));
  }
  publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw DdsError("cannot create publisher/subscriber");
  }
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

eprosima::fastdds::dds::Topic* Participant::topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = topics_.find(name); it != topics_.end()) {
    return it->second;
  }
  const std::string type_name = type.get_type_name();
  type.register_type(participant_);
  auto* t = participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) {
    throw DdsError("cannot create topic " + name);
  }
  topics_[name] = t;
  return t;
}

}  // namespace lunar::dds
