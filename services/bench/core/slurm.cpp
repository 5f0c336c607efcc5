#include "lunar/bench/slurm.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lunar::bench {
namespace {

/// A name Slurm and a shell take as one word: letters, digits, - _ . (others become _).
std::string job_name_of(const std::string& campaign) {
  std::string n = "lunar-" + campaign;
  for (char& ch : n) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '-' ||
                    ch == '_' || ch == '.';
    if (!ok) {
      ch = '_';
    }
  }
  return n;
}

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument("slurm array: " + what);
  }
}

/// Whether a text has a newline or NUL (which no word of the script may hold).
bool one_line(const std::string& s) {
  return s.find('\n') == std::string::npos && s.find('\r') == std::string::npos && s.find('\0') == std::string::npos;
}

/// key=value words of a line.
std::vector<std::pair<std::string, std::string>> words_of(const std::string& line) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(line);
  std::string w;
  while (in >> w) {
    const std::size_t eq = w.find('=');
    if (eq != std::string::npos && eq > 0) {
      out.emplace_back(w.substr(0, eq), w.substr(eq + 1));
    }
  }
  return out;
}

}  // namespace

std::string shell_word(const std::string& s) {
  std::string q = "'";
  for (const char ch : s) {
    q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  }
  return q + "'";
}

int slurm_time_limit_min(const std::vector<SlurmTask>& tasks) {
  double longest_s = 0.0;
  for (const SlurmTask& t : tasks) {
    longest_s = std::max(longest_s, t.limit_s);
  }
  // the limit, timeout's 10 s of kill-after, and a minute for the task's start and end
  return static_cast<int>(std::ceil((longest_s + 10.0 + 60.0) / 60.0));
}

std::string slurm_array_script(const SlurmArraySpec& spec) {
  require(!spec.tasks.empty(), "tasks: none (a campaign with every run finished submits nothing)");
  require(spec.tasks.size() <= 100000, "tasks = " + std::to_string(spec.tasks.size()) + ": at most 100000");
  require(spec.cpus_per_task >= 1 && spec.cpus_per_task <= 1024,
          "cpus_per_task = " + std::to_string(spec.cpus_per_task) + ": must be in [1, 1024]");
  require(spec.mem_mb >= 1 && spec.mem_mb <= 16 * 1024 * 1024,
          "mem_mb = " + std::to_string(spec.mem_mb) + ": must be in [1, 16777216]");
  require(spec.max_running >= 0, "max_running = " + std::to_string(spec.max_running) + ": must be >= 0");
  require(spec.domain_base >= 0 && spec.domain_span >= 1 && spec.domain_base + spec.domain_span - 1 <= 232,
          "domains " + std::to_string(spec.domain_base) + " + [0, " + std::to_string(spec.domain_span) +
              "): must lie in [0, 232]");
  require(!spec.log_dir.empty() && spec.log_dir.front() == '/' && one_line(spec.log_dir) &&
              spec.log_dir.find_first_of("% \t#\"'\\") == std::string::npos,
          "log_dir = " + spec.log_dir +
              ": must be an absolute path of one line, without %, blanks, #, quotes or \\ (an #SBATCH line's word)");
  require(spec.partition.find_first_of(" \t\n\r'\"\\") == std::string::npos,
          "partition = " + spec.partition + ": must be one word");

  const std::size_t n = spec.tasks.size();
  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# lunar-bench campaign " << job_name_of(spec.campaign).substr(6) << " on Slurm: " << n
    << " runs, one task each, every task a full bench.\n"
    << "# Written by lunar-bench campaign --engine slurm, which submits it, waits for the array and\n"
    << "# gathers each run's results.\n"
    << "#SBATCH --job-name=" << job_name_of(spec.campaign) << "\n"
    << "#SBATCH --array=0-" << n - 1;
  if (spec.max_running > 0) {
    s << "%" << spec.max_running;
  }
  s << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << spec.cpus_per_task << "\n"
    << "#SBATCH --mem=" << spec.mem_mb << "M\n"
    << "#SBATCH --time=" << slurm_time_limit_min(spec.tasks) << "\n"
    << "#SBATCH --output=" << spec.log_dir << "/task-%a.log\n";
  if (!spec.partition.empty()) {
    s << "#SBATCH --partition=" << spec.partition << "\n";
  }
  bool any_domain = false;
  for (const SlurmTask& t : spec.tasks) {
    any_domain = any_domain || std::find(t.argv.begin(), t.argv.end(), kSlurmDomainWord) != t.argv.end();
  }
  s << "set -u\n"
    << "k=${SLURM_ARRAY_TASK_ID:?this script is a Slurm job array: sbatch it}\n"
    << "domain=$((" << spec.domain_base << " + k % " << spec.domain_span << "))\n"
    << "case \"$k\" in\n";
  for (std::size_t k = 0; k < n; ++k) {
    const SlurmTask& t = spec.tasks[k];
    require(!t.argv.empty(), "tasks[" + std::to_string(k) + "].argv: empty");
    require(!t.run_dir.empty() && t.run_dir.front() == '/' && one_line(t.run_dir),
            "tasks[" + std::to_string(k) + "].run_dir = " + t.run_dir + ": must be an absolute path of one line");
    require(t.limit_s >= 1.0 && t.limit_s <= 30.0 * 86400.0,
            "tasks[" + std::to_string(k) + "].limit_s = " + std::to_string(t.limit_s) + ": must be in [1, 2592000]");
    s << k << ")\n  run=" << shell_word(t.run_dir) << "\n  limit_s=" << static_cast<long long>(std::ceil(t.limit_s))
      << "\n  set --";
    for (const std::string& w : t.argv) {
      require(one_line(w), "tasks[" + std::to_string(k) + "].argv: a word of more than one line");
      s << " " << (w == kSlurmDomainWord ? std::string("\"$domain\"") : shell_word(w));
    }
    s << "\n  ;;\n";
  }
  s << "*)\n  echo \"task $k: not a task of this array (0.." << n - 1 << ")\" >&2\n  exit 2\n  ;;\nesac\n"
    << "start_ns=$(date +%s%N)\n";
  if (any_domain) {
    // The lock is held by the bench and every process it starts (fd 9): while any of them lives,
    // no other task on this node flies on the domain.
    s << "lock=\"${TMPDIR:-/tmp}/lunar-bench-domain-$domain.lock\"\n"
      << "exec 9> \"$lock\"\n"
      << "if flock -w \"$limit_s\" 9; then\n"
      << "  timeout -k 10 \"$limit_s\" \"$@\" > \"$run/bench.log\" 2>&1\n"
      << "  code=$?\n"
      << "else\n"
      << "  echo \"slurm task $k: DDS domain $domain stayed taken (lock $lock) for $limit_s s\" > \"$run/bench.log\"\n"
      << "  code=75\n"
      << "fi\n"
      << "exec 9>&-\n";
  } else {
    s << "timeout -k 10 \"$limit_s\" \"$@\" > \"$run/bench.log\" 2>&1\n"
      << "code=$?\n";
  }
  s << "end_ns=$(date +%s%N)\n"
    << "printf 'exit=%d wall_ns=%d node=%s job=%s task=%s\\n' \"$code\" \"$((end_ns - start_ns))\" \"$(hostname)\" "
       "\"${SLURM_ARRAY_JOB_ID:-?}\" \"$k\" > \"$run/slurm-task.txt.tmp\"\n"
    << "mv -f \"$run/slurm-task.txt.tmp\" \"$run/slurm-task.txt\"\n"
    << "exit \"$code\"\n";
  return s.str();
}

std::optional<std::string> parse_sbatch_job_id(const std::string& out) {
  // the last line that is an id ("123" or "123;cluster"): sbatch may print warnings before it
  std::optional<std::string> id;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find(';'));
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) {
      line.pop_back();
    }
    if (!line.empty() && line.size() <= 18 &&
        std::all_of(line.begin(), line.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      id = line;
    }
  }
  return id;
}

std::optional<SlurmTaskEnd> parse_task_end(const std::string& text) {
  SlurmTaskEnd e;
  bool has_exit = false;
  bool has_wall = false;
  try {
    for (const auto& [key, value] : words_of(text.substr(0, text.find('\n')))) {
      std::size_t used = 0;
      if (key == "exit") {
        e.exit_code = std::stoi(value, &used);
        has_exit = used == value.size() && e.exit_code >= 0 && e.exit_code <= 255;
      } else if (key == "wall_ns") {
        e.wall_ns = std::stoll(value, &used);
        has_wall = used == value.size() && e.wall_ns >= 0;
      } else if (key == "node") {
        e.node = value;
      } else if (key == "job") {
        e.job = value;
      } else if (key == "task") {
        e.task = std::stoi(value, &used);
      }
    }
  } catch (const std::exception&) {  // stoi / stoll: not a number, out of range
    return std::nullopt;
  }
  if (!has_exit || !has_wall) {
    return std::nullopt;
  }
  return e;
}

std::optional<SlurmJobRecord> parse_scontrol_job(const std::string& line) {
  SlurmJobRecord r;
  bool has_state = false;
  for (const auto& [key, value] : words_of(line)) {
    if (key == "JobState") {
      r.state = value;
      has_state = true;
    } else if (key == "Reason") {
      r.reason = value;
    } else if (key == "ExitCode") {
      r.exit_code = value;
    } else if (key == "NodeList") {
      r.node = value;
    }
  }
  if (!has_state) {
    return std::nullopt;
  }
  return r;
}

SlurmQueue parse_squeue(const std::string& out) {
  SlurmQueue q;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string task;
    std::string state;
    if (!(w >> task >> state)) {
      continue;
    }
    if (state == "PENDING") {
      ++q.pending;
    } else if (state == "RUNNING") {
      ++q.running;
    } else {
      ++q.other;
    }
  }
  return q;
}

}  // namespace lunar::bench
