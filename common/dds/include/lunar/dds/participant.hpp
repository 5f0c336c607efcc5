#pragma once
/// A DDS participant created from the bench's XML profiles, owning every entity it creates.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lunar/common/restart_ids.hpp"

namespace lunar::dds {

/// A failure of the DDS layer (profile file not loadable, entity not creatable).
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using lunar::kRestartParticipantIdBase;  // lunar/common/restart_ids.hpp
using lunar::kRestartParticipantIdLast;

/// How to create a participant.
struct ParticipantOptions {
  int domain_id = 0;
  std::string profiles_file;                  ///< XML profiles (deploy/profiles/lunar.xml)
  std::string profile = "lunar_participant";  ///< participant profile name in that file
  std::string name;                           ///< participant name seen in discovery
  /// The RTPS participant id (-1: the first free one). A restarted service takes
  /// kRestartParticipantIdBase + its restart: never the killed one's, whose shared-memory port
  /// is still full of what the writers pushed into it after the kill (a new participant that got
  /// the same id, and so the same port, received nothing over shared memory).
  int participant_id = -1;
  /// DDS Security (authentication PKI-DH, access control, AES-GCM-GMAC) from this folder, made
  /// by deploy/security/make-security.sh; "": none. The identity's files are
  /// security_files(security_dir, identity).
  std::string security_dir{};
  std::string identity{};  ///< the certificate's name in security_dir (default: name)
};

/// The files DDS Security reads for identity in dir, in the order of the properties:
/// identity_ca.pem, IDENTITY.pem, IDENTITY.key, permissions_ca.pem, governance.p7s,
/// permissions-IDENTITY.p7s.
std::vector<std::string> security_files(const std::string& dir, const std::string& identity);

/// The participant properties of DDS Security for identity in dir: the builtin plugins
/// (PKI-DH, Access-Permissions, AES-GCM-GMAC) and their files. Throws lunar::ConfigError naming
/// the first file that cannot be read.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                     const std::string& identity);

/// Default profiles file: $LUNAR_DDS_PROFILES, else the source tree's deploy/profiles/lunar.xml.
std::string default_profiles_file();

/// The source tree's deploy/security/make-security.sh (the CAs, certificates and signed
/// documents of DDS Security).
std::string security_script();

/// Domain id: the CLI value when given (>= 0), else $LUNAR_DOMAIN, else 0. Throws
/// lunar::ConfigError when out of [0, 232].
int resolve_domain_id(int cli_value);

class Participant {
 public:
  explicit Participant(const ParticipantOptions& opts);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// Registers the type (once) and returns the topic of that name (created once).
  eprosima::fastdds::dds::Topic* topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::DomainParticipant* get() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  const std::string& name() const { return name_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::mutex mutex_;
  std::string name_;
};

}  // namespace lunar::dds
