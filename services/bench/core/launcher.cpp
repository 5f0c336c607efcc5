#include "lunar/bench/launcher.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

extern char** environ;

namespace lunar::bench {

pid_t spawn_process(const std::vector<std::string>& argv, const std::string& log_path, const SpawnOptions& how,
                    std::string& error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | (how.truncate_log ? O_TRUNC : O_APPEND), 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);  // the child starts with no signal blocked
  short flags = POSIX_SPAWN_SETSIGMASK;
  if (how.own_group) {
    posix_spawnattr_setpgroup(&attr, 0);
    flags |= POSIX_SPAWN_SETPGROUP;
  }
  posix_spawnattr_setflags(&attr, flags);
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) {
    args.push_back(const_cast<char*>(a.c_str()));
  }
  args.push_back(nullptr);
  pid_t pid = -1;
  // spawnp: a hosts file's prefix (ip) is looked up in PATH; the services' paths are absolute.
  const int rc = posix_spawnp(&pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    error = std::string("cannot start ") + argv[0] + ": " + std::strerror(rc);
    return -1;
  }
  return pid;
}

pid_t PosixLauncher::spawn(const std::vector<std::string>& argv, const std::string& log_path, std::string& error) {
  return spawn_process(argv, log_path, SpawnOptions{}, error);
}

std::optional<int> PosixLauncher::poll(pid_t pid) {
  if (auto it = exited_.find(pid); it != exited_.end()) {
    return it->second;
  }
  int status = 0;
  const pid_t r = ::waitpid(pid, &status, WNOHANG);
  if (r == 0) {
    return std::nullopt;
  }
  int code = 255;
  if (r == pid) {
    code = WIFEXITED(status) ? WEXITSTATUS(status) : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255);
  }
  exited_[pid] = code;
  return code;
}

bool PosixLauncher::stopped(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(stat, text);
  // pid (comm) STATE ...: the comm may hold spaces and parentheses, the state follows the last ')'
  const std::size_t close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && (text[close + 2] == 'T' || text[close + 2] == 't');
}

void PosixLauncher::resume(pid_t pid) {
  ::kill(pid, SIGCONT);
}

void PosixLauncher::terminate(pid_t pid) {
  // A stopped process (SIGSTOP, a stall) handles SIGTERM only once it runs again: continued, it
  // stops cleanly (the monitor closes its recording).
  ::kill(pid, SIGCONT);
  ::kill(pid, SIGTERM);
}
void PosixLauncher::kill(pid_t pid) {
  ::kill(pid, SIGKILL);
}

pid_t FakeLauncher::spawn(const std::vector<std::string>& argv, const std::string&, std::string&) {
  spawned.push_back(argv);
  return next_++;
}
std::optional<int> FakeLauncher::poll(pid_t pid) {
  if (auto it = exit_codes_.find(pid); it != exit_codes_.end()) {
    return it->second;
  }
  return std::nullopt;
}
void FakeLauncher::terminate(pid_t pid) {
  terminated.push_back(pid);
  if (exit_on_terminate && exit_codes_.count(pid) == 0) {
    exit_codes_[pid] = 0;
  }
}
void FakeLauncher::kill(pid_t pid) {
  killed.push_back(pid);
  if (exit_codes_.count(pid) == 0) {
    exit_codes_[pid] = 128 + 9;
  }
}

std::map<pid_t, int> stop_all(ProcessLauncher& launcher, const std::vector<pid_t>& pids, double grace_s, Clock& clock) {
  std::map<pid_t, int> codes;
  for (pid_t p : pids) {
    if (auto c = launcher.poll(p)) {
      codes[p] = *c;
    } else {
      launcher.terminate(p);
    }
  }
  const double deadline_s = clock.now_s() + grace_s;
  while (codes.size() < pids.size() && clock.now_s() < deadline_s) {
    for (pid_t p : pids) {
      if (codes.count(p) == 0) {
        if (auto c = launcher.poll(p)) {
          codes[p] = *c;
        }
      }
    }
    if (codes.size() < pids.size()) {
      clock.sleep_for(0.01);
    }
  }
  for (pid_t p : pids) {
    if (codes.count(p) == 0) {
      launcher.kill(p);
      for (int i = 0; i < 500; ++i) {  // 5 s
        if (auto c = launcher.poll(p)) {
          codes[p] = *c;
          break;
        }
        clock.sleep_for(0.01);
      }
    }
  }
  return codes;
}

std::map<pid_t, int> stop_all(ProcessLauncher& launcher, const std::vector<pid_t>& pids, double grace_s) {
  SteadyClock clock;
  return stop_all(launcher, pids, grace_s, clock);
}

}  // namespace lunar::bench

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string_view>

namespace lunar::bench {

std::vector<std::string> list_dds_shm(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
        name.rfind("fast_datasharing_", 0) == 0) {
      out.push_back(name);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<int> dds_shm_port(const std::string& name) {
  std::string_view n(name);
  if (n.rfind("sem.", 0) == 0) {
    n.remove_prefix(4);
  }
  constexpr std::string_view kPrefix = "fastrtps_port";
  if (n.rfind(kPrefix, 0) != 0) {
    return std::nullopt;
  }
  n.remove_prefix(kPrefix.size());
  for (const std::string_view suffix : {"_el", "_mutex"}) {
    if (n.size() > suffix.size() && n.substr(n.size() - suffix.size()) == suffix) {
      n.remove_suffix(suffix.size());
      break;
    }
  }
  if (n.empty() || n.size() > 5 || !std::all_of(n.begin(), n.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(std::string(n));
}

namespace {

/// Every file of dir that a live process has mapped or open.
std::set<std::string> shm_in_use(const std::string& dir) {
  std::set<std::string> in_use;
  std::error_code ec;
  for (const auto& proc : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), ::isdigit)) {
      continue;
    }
    std::ifstream maps(proc.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const auto at = line.find(dir + "/");
      if (at != std::string::npos) {
        in_use.insert(line.substr(at + dir.size() + 1));
      }
    }
    std::error_code ec2;
    for (const auto& fd : std::filesystem::directory_iterator(proc.path() / "fd", ec2)) {
      std::error_code ec3;
      const auto target = std::filesystem::read_symlink(fd.path(), ec3).string();
      if (!ec3 && target.rfind(dir + "/", 0) == 0) {
        in_use.insert(target.substr(dir.size() + 1));
      }
    }
  }
  return in_use;
}

}  // namespace

std::vector<std::string> remove_orphan_dds_shm(const std::vector<std::string>& keep, int domain_id,
                                               const std::string& dir, bool ports_only, double others_min_age_s) {
  // The RTPS well-known ports of a domain (port base 7400, domain gain 250).
  const int first_port = 7400 + 250 * domain_id;
  const std::set<std::string> kept(keep.begin(), keep.end());
  std::map<int, std::vector<std::string>> ports;
  std::vector<std::string> others;
  for (const auto& n : list_dds_shm(dir)) {
    const std::optional<int> port = dds_shm_port(n);
    if (port) {
      if (*port >= first_port && *port < first_port + 250) {
        ports[*port].push_back(n);
      }
    } else if (!ports_only && kept.count(n) == 0) {
      others.push_back(n);
    }
  }
  if (ports.empty() && others.empty()) {
    return {};
  }
  const std::set<std::string> in_use = shm_in_use(dir);
  std::vector<std::string> candidates;
  for (const auto& [port, files] : ports) {
    if (std::none_of(files.begin(), files.end(), [&](const std::string& f) { return in_use.count(f) > 0; })) {
      candidates.insert(candidates.end(), files.begin(), files.end());
    }
  }
  const auto now = std::filesystem::file_time_type::clock::now();
  for (const auto& n : others) {
    std::error_code age_ec;
    const auto written = std::filesystem::last_write_time(std::filesystem::path(dir) / n, age_ec);
    // At start (an age given): only this user's files (a process of another user, or of another
    // PID namespace sharing /dev/shm, may be invisible in /proc).
    struct stat st {};
    const bool old_enough = others_min_age_s <= 0.0 ||
                            (!age_ec && std::chrono::duration<double>(now - written).count() >= others_min_age_s &&
                             ::stat((std::filesystem::path(dir) / n).c_str(), &st) == 0 && st.st_uid == ::geteuid());
    if (in_use.count(n) == 0 && old_enough) {
      candidates.push_back(n);
    }
  }
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& n : candidates) {
    if (std::filesystem::remove(std::filesystem::path(dir) / n, ec)) {
      removed.push_back(n);
    }
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

std::vector<std::string> remove_dead_dds_shm(int domain_id, const std::string& dir) {
  return remove_orphan_dds_shm({}, domain_id, dir, false, kOrphanSegmentAgeS);
}

}  // namespace lunar::bench
