#pragma once
/// Process launch, the bench's hardware boundary toward the OS: a real POSIX implementation and
/// a fake for tests.

#include <sys/types.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "lunar/bench/clock.hpp"

namespace lunar::bench {

/// Starts, polls and stops child processes.
class ProcessLauncher {
 public:
  virtual ~ProcessLauncher() = default;
  /// Starts argv[0] with argv, stdout and stderr appended to log_path. Returns the pid, or -1
  /// with error set.
  virtual pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path, std::string& error) = 0;
  /// The exit code once the process ended (128 + signal when killed by one), else nullopt.
  virtual std::optional<int> poll(pid_t pid) = 0;
  /// Sends SIGTERM (graceful) or SIGKILL.
  virtual void terminate(pid_t pid) = 0;
  virtual void kill(pid_t pid) = 0;
  /// Whether the process is stopped (SIGSTOP, a debugger): a stall's cause the bench can name.
  virtual bool stopped(pid_t /*pid*/) { return false; }
  /// Continues a stopped process (SIGCONT), so that it can stop cleanly.
  virtual void resume(pid_t /*pid*/) {}
};

/// How spawn_process starts a child.
struct SpawnOptions {
  bool truncate_log = false;  ///< start the log afresh (default: append to it)
  bool own_group = false;     ///< a process group of its own (killed as one with kill(-pid))
};

/// posix_spawnp of argv[0] (a name without / is looked up in PATH) with stdout and stderr to log_path, stdin from
/// /dev/null and no signal blocked; -1 and error ("cannot start X: reason") when it cannot.
pid_t spawn_process(const std::vector<std::string>& argv, const std::string& log_path, const SpawnOptions& how,
                    std::string& error);

/// Real processes: posix_spawn, waitpid, kill by pid (never by name).
class PosixLauncher : public ProcessLauncher {
 public:
  pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path, std::string& error) override;
  std::optional<int> poll(pid_t pid) override;
  void terminate(pid_t pid) override;
  void kill(pid_t pid) override;
  /// From /proc/PID/stat: state T (stopped) or t (traced).
  bool stopped(pid_t pid) override;
  void resume(pid_t pid) override;

 private:
  std::map<pid_t, int> exited_;
};

/// Test double: records spawns; processes "exit" when the test says so.
class FakeLauncher : public ProcessLauncher {
 public:
  pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path, std::string& error) override;
  std::optional<int> poll(pid_t pid) override;
  void terminate(pid_t pid) override;
  void kill(pid_t pid) override;

  bool stopped(pid_t pid) override { return stopped_.count(pid) > 0; }
  void resume(pid_t pid) override {
    stopped_.erase(pid);
    resumed.push_back(pid);
  }

  /// Makes pid exit with code.
  void exit(pid_t pid, int code) { exit_codes_[pid] = code; }
  /// Makes pid stopped (SIGSTOP) as the kernel would report it, until resume().
  void stop(pid_t pid) { stopped_.insert(pid); }
  /// When true, terminate() makes a process exit with 0 (a well-behaved service).
  bool exit_on_terminate = true;
  std::vector<std::vector<std::string>> spawned;
  std::vector<pid_t> terminated;
  std::vector<pid_t> killed;
  std::vector<pid_t> resumed;

 private:
  pid_t next_ = 1000;
  std::map<pid_t, int> exit_codes_;
  std::set<pid_t> stopped_;
};

/// Stops every pid still running: SIGTERM, up to grace_s [s] of waiting, then SIGKILL and up to
/// 5 s more for each. Returns the exit code of each (pid -> code); a pid that outlives SIGKILL
/// has none. Time runs on clock.
std::map<pid_t, int> stop_all(ProcessLauncher& launcher, const std::vector<pid_t>& pids, double grace_s, Clock& clock);
/// The same on the steady clock.
std::map<pid_t, int> stop_all(ProcessLauncher& launcher, const std::vector<pid_t>& pids, double grace_s);

}  // namespace lunar::bench

namespace lunar::bench {

/// Names of the Fast DDS shared-memory files in dir (fastrtps_*, sem.fastrtps_*, fast_datasharing_*).
std::vector<std::string> list_dds_shm(const std::string& dir = "/dev/shm");

/// The port a Fast DDS shared-memory file belongs to (fastrtps_port7411, its _el lock file,
/// sem.fastrtps_port7411_mutex), or nothing for the other files (segments, data sharing).
std::optional<int> dds_shm_port(const std::string& name);

/// A port of domain_id's (7400 + 250 * domain_id and the 249 after it) is dead when none of its
/// files (fastrtps_portN, its _el lock file, sem.fastrtps_portN_mutex) is mapped or held open
/// by a live process: what a SIGKILLed participant leaves, and now and then a clean one (a
/// participant attaching to a port while its owner leaves). A dead port's files mislead the
/// next participant that gets its number: one such port left a run's sensor emulator without a
/// single sample. Other domains' ports are never touched (a bench beside this one).

/// Removes the files of domain_id's dead ports, and, unless ports_only, the other Fast DDS
/// shared-memory files of dir (segments, data sharing) that are not in `keep` and that no live
/// process maps or holds open; with others_min_age_s, only those of this user made at least that
/// long ago (tmpfs does not date writes through a mapping: the age is the file's making).
/// Returns the names removed, sorted.
std::vector<std::string> remove_orphan_dds_shm(const std::vector<std::string>& keep, int domain_id,
                                               const std::string& dir = "/dev/shm", bool ports_only = false,
                                               double others_min_age_s = 0.0);

/// A segment or data-sharing file of this user that no live process maps or holds open, made this
/// long ago, is what a crashed run left (a participant maps its segment within milliseconds of
/// making it, and keeps it mapped while it lives): a bench sweeps such files at start (16 MiB each).
inline constexpr double kOrphanSegmentAgeS = 60.0;

/// Before a run's first participant exists: removes the files of domain_id's dead ports, and
/// the segments and data-sharing files of any domain that no live process uses, of this user,
/// made over kOrphanSegmentAgeS ago (an earlier crash, of this bench or another, never breaks or
/// fills up a later run). Returns the names removed, sorted.
std::vector<std::string> remove_dead_dds_shm(int domain_id, const std::string& dir = "/dev/shm");

}  // namespace lunar::bench
