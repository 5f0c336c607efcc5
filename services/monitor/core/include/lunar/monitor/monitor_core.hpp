#pragma once
/// Monitor core: per-stream bookkeeping of every sample (count, sequence gaps, digest of the
/// serialized bytes) and process liveness from heartbeats. Pure: no DDS, no clock (the node
/// passes wall time in for liveness, sim time for samples).

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "lunar/common/digest.hpp"
#include "lunar/monitor/omgidl.hpp"

namespace lunar::monitor {

/// One writer's stream on one topic.
struct StreamStats {
  std::uint64_t samples = 0;
  std::uint64_t gaps = 0;          ///< samples missing according to header.seq
  std::uint64_t out_of_order = 0;  ///< seq not above the highest before it (each repeat or late one)
  std::uint32_t first_seq = 0;     ///< header.seq of the first sample recorded
  /// A recorder that joined mid-run (a restart's new segment): the samples of this writer before
  /// its first one here (first_seq - 1), recorded by the earlier segments or lost while no
  /// recorder ran; never counted as gaps.
  std::uint64_t before_first = 0;
  std::uint32_t last_seq = 0;         ///< the highest seq recorded
  std::int64_t last_sim_time_ns = 0;  ///< the sim time of that sample
  /// Samples with a NaN or an infinity in a float or double member: recorded as they came (a
  /// recorder keeps what was sent), counted here; what the monitor derives (the trajectory, the
  /// reference) skips them.
  std::uint64_t non_finite = 0;
  Digest digest;
};

class StreamTracker {
 public:
  /// joined_mid_run: the recorder started after the writers (a restart): what a writer sent
  /// before its first sample here is before_first, not a gap.
  explicit StreamTracker(bool joined_mid_run = false) : joined_mid_run_(joined_mid_run) {}
  /// Records one sample of topic from source with header seq and its serialized bytes; finite:
  /// whether every float and double of it is (NonFiniteCheck), else it counts as non_finite.
  void add(const std::string& topic, const std::string& source, std::uint32_t seq, std::int64_t sim_time_ns,
           const std::uint8_t* bytes, std::size_t size, bool finite = true);
  /// Streams keyed "topic/source".
  const std::map<std::string, StreamStats>& streams() const { return streams_; }
  std::uint64_t total_gaps() const;
  std::uint64_t total_samples() const;
  /// The sum of before_first over every stream.
  std::uint64_t total_before_first() const;
  /// The sum of non_finite over every stream.
  std::uint64_t total_non_finite() const;
  /// One digest over every stream (in key order), for comparing runs in one line.
  std::string combined_digest() const;

 private:
  bool joined_mid_run_;
  std::map<std::string, StreamStats> streams_;
};

/// Finds a NaN or an infinity in the CDR samples of one IDL struct: every float and double member,
/// array elements one by one.
class NonFiniteCheck {
 public:
  enum class Result { kFinite, kNonFinite, kUndecodable };

  /// type_name of schema ("lunar::msg::TruthState"); throws std::invalid_argument when the schema
  /// has no such struct.
  NonFiniteCheck(omgidl::Schema schema, std::string type_name);
  /// kNonFinite: *what is the first non-finite value's column and value ("r_I_m[2] = nan");
  /// kUndecodable (the sample does not decode with the schema: not checked): *what is why.
  Result check(std::span<const std::uint8_t> cdr, std::string* what);

 private:
  omgidl::Schema schema_;
  std::string type_name_;
  std::vector<std::string> columns_;
  std::vector<std::size_t> floating_;
  std::vector<std::string> values_;
};

/// Liveness of processes from their heartbeats.
class Liveness {
 public:
  explicit Liveness(std::int64_t timeout_ns) : timeout_ns_(timeout_ns) {}
  void heard(const std::string& process, std::int64_t wall_ns) { last_[process] = wall_ns; }
  /// Processes heard before whose last heartbeat is older than the timeout at now_ns.
  std::vector<std::string> stale(std::int64_t now_ns) const;
  bool known(const std::string& process) const { return last_.count(process) != 0; }

 private:
  std::int64_t timeout_ns_;
  std::map<std::string, std::int64_t> last_;
};

}  // namespace lunar::monitor
