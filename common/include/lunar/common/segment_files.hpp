#pragma once
/// The names of a recording segment's files in OUT, one place for the monitor that writes them
/// and the bench and campaign runner that read them: segment 0 is recording.mcap, digest.json,
/// trajectory.csv; segment N (after the N-th restart of the monitor) recording-N.mcap, ...

#include <string>

namespace lunar {

/// "STEM.EXT" for segment 0, "STEM-N.EXT" for segment N.
inline std::string segment_file(const std::string& stem, const std::string& ext, int segment) {
  return stem + (segment > 0 ? "-" + std::to_string(segment) : std::string()) + "." + ext;
}

}  // namespace lunar
