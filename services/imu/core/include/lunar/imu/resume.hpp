#pragma once
/// The intake of a restarted sensor emulator (lunar-imu --resume). It joins a bench mid-run:
/// the first truth it must answer is the plant's replay (lunar/replay/TruthState: every truth the
/// plant published after the flight computer's last command, which the killed emulator may not
/// have answered), then the live truth. The two arrive on their own topics in any interleaving;
/// this puts them in the plant's order (its header seq), starting at the replay's first sample,
/// and holds them until the emulator's own writers are matched (a sample written before its
/// readers are known is lost). Pure: no DDS, no clock, no threads.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <utility>

#include "lunar/imu/imu_core.hpp"

namespace lunar::imu {

/// Orders a resumed emulator's truth (see the file comment); not thread-safe (the node locks).
class ResumeIntake {
 public:
  /// capacity: the most truths held (waiting for the replay or for the writers) before the
  /// newest are refused as overflows.
  explicit ResumeIntake(std::size_t capacity = 4096) : capacity_(capacity) {}

  /// One truth sample with the plant's header seq, from the replay (replayed) or the live topic.
  /// A reliable writer delivers in order, so the first replayed sample is the replay's oldest:
  /// the intake starts there and drops whatever came before it. A sample before the next one
  /// to answer is a duplicate (the replay and the live topic both carry it): dropped, counted.
  void offer(std::uint32_t seq, const TruthInput& truth, bool replayed);

  /// The writers are matched: next() may hand out samples from now on.
  void open() { open_ = true; }

  /// The next truth to answer with its seq, in the plant's order: nullopt before open(), before
  /// the replay started, or while the next one has not arrived yet.
  std::optional<std::pair<std::uint32_t, TruthInput>> next();

  /// The replay's first seq (the first answered), nullopt before it came.
  std::optional<std::uint32_t> first_seq() const { return first_; }
  /// The seq next() waits for (meaningful once first_seq() is set).
  std::uint32_t next_seq() const { return next_; }
  /// True when the replay started and later samples are held but not the next one: a gap that
  /// only a late or lost sample explains (in lockstep every truth is reliable, so it comes).
  bool waiting_for_gap() const { return first_ && !held_.empty() && held_.begin()->first != next_; }
  /// Samples dropped: before the replay's start, or a second copy of one held or answered.
  std::uint64_t duplicates() const { return duplicates_; }
  /// Samples refused because capacity were held (a fault: the refused one may be needed).
  std::uint64_t overflows() const { return overflows_; }
  /// Samples handed out by next().
  std::uint64_t answered() const { return answered_; }
  /// Samples held now.
  std::size_t held() const { return held_.size(); }

 private:
  std::size_t capacity_;
  bool open_ = false;
  std::optional<std::uint32_t> first_;
  std::uint32_t next_ = 0;  ///< seq of the next truth to answer (valid once first_ is set)
  std::map<std::uint32_t, TruthInput> held_;
  std::uint64_t duplicates_ = 0;
  std::uint64_t overflows_ = 0;
  std::uint64_t answered_ = 0;
};

}  // namespace lunar::imu
