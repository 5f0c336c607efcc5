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
  participant_ = factory->create_participant(opts.domain_id, qos);
  if (participant_ == nullptr) {
    throw DdsError("cannot create participant with profile " + opts.profile + " on domain " +
                   std::to_string(opts.domain_id));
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
