#include "node/campaign_runner.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "lunar/bench/campaign.hpp"
#include "lunar/bench/flight.hpp"
#include "lunar/bench/launcher.hpp"
#include "lunar/bench/slurm.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/common/segment_files.hpp"
#include "node/bench_node.hpp"

namespace lunar::bench {
namespace {

namespace fs = std::filesystem;
using Steady = std::chrono::steady_clock;

std::atomic<int> g_interrupt{0};  // the signal that asked the campaign to stop

void on_signal(int sig) {
  g_interrupt.store(sig);
}

double since_s(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes a file whole (a temporary renamed over it: a reader never sees half of it). Throws
/// std::runtime_error naming the file.
void write_text(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      throw std::runtime_error(tmp.string() + ": cannot write");
    }
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) {
    throw std::runtime_error(p.string() + ": cannot write: " + ec.message());
  }
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) {
    return nullptr;
  }
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

/// The last lines of a log, for an error's reason.
std::string log_tail(const fs::path& p, std::size_t lines) {
  const std::string t = read_text(p);
  std::size_t pos = t.size();
  for (std::size_t n = 0; n <= lines && pos > 0; ++n) {
    pos = t.rfind('\n', pos - 1);
    if (pos == std::string::npos) {
      pos = 0;
      break;
    }
  }
  std::string tail = t.substr(pos == 0 ? 0 : pos + 1);
  std::replace(tail.begin(), tail.end(), '\n', ' ');
  return tail.size() > 400 ? tail.substr(tail.size() - 400) : tail;
}

/// One bench in flight.
struct Job {
  int run = 0;
  int slot = 0;
  pid_t pid = -1;
  Steady::time_point started;
  double deadline_s = 0.0;  ///< wall seconds after which it is called hung and killed
  bool term_sent = false;
  Steady::time_point term_at;
  std::string hint;  ///< why the runner ended it ("" when it exited by itself)
};

/// A bench in a process group of its own (the bench and its services, killed as one), its log
/// started afresh.
pid_t spawn_group(const std::vector<std::string>& argv, const fs::path& log, std::string& error) {
  return spawn_process(argv, log.string(), SpawnOptions{true, true}, error);
}

/// When a run's bench is hung: --hang-after-s, else the bench's own limit for the scenario (as
/// lunar-bench run derives it) + 30 s of discovery + 60 s of stopping.
double hang_deadline_s(const Campaign& c, const Scenario& sc, const CampaignOptions& opts) {
  if (opts.hang_after_s > 0) {
    return opts.hang_after_s;
  }
  const double bench_limit_s =
      c.run_timeout_s > 0 ? c.run_timeout_s : std::max(120.0, static_cast<double>(sc.duration_ns) * 1e-9 + 60.0);
  return bench_limit_s + 30.0 + 60.0;
}

/// The exit code of a job's bench once it ended (128 + N for signal N; 255 when there is no such
/// child any more), after killing whatever of its group is left; nullopt while it runs.
std::optional<int> reap(const Job& j) {
  int status = 0;
  const pid_t r = ::waitpid(j.pid, &status, WNOHANG);
  if (r != j.pid && r >= 0) {
    return std::nullopt;
  }
  ::kill(-j.pid, SIGKILL);  // anything of its group left behind
  if (r < 0) {
    return 255;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255);
}

/// Asks a job's bench to stop (it writes what it has), as Ctrl-C would.
void interrupt(Job& j) {
  ::kill(-j.pid, SIGINT);
  j.term_sent = true;
  j.term_at = Steady::now();
  j.hint = "interrupted";
}

/// Past its deadline a job is hung: SIGTERM to its group, and SIGKILL 10 s after any signal.
void watchdog(Job& j, bool hang_after_given) {
  if (!j.term_sent && since_s(j.started) > j.deadline_s) {
    j.hint = "hung: no end after " + std::to_string(static_cast<int>(j.deadline_s)) + " s of wall time " +
             (hang_after_given ? std::string("(--hang-after-s)") : "(the bench's own limit and its stopping)") +
             ": killed";
    ::kill(-j.pid, SIGTERM);
    j.term_sent = true;
    j.term_at = Steady::now();
  } else if (j.term_sent && since_s(j.term_at) > 10.0) {
    ::kill(-j.pid, SIGKILL);
  }
}

std::string eta_text(double s) {
  if (!std::isfinite(s) || s < 0) {
    return "?";
  }
  const int t = static_cast<int>(std::lround(s));
  char b[32];
  if (t >= 3600) {
    std::snprintf(b, sizeof b, "%dh%02dm", t / 3600, (t / 60) % 60);
  } else {
    std::snprintf(b, sizeof b, "%dm%02ds", t / 60, t % 60);
  }
  return b;
}

/// The progress line: a bar, runs done, pass / fail / error, the ETA.
class ProgressBar {
 public:
  ProgressBar(bool on, int total, int already) : on_(on), tty_(::isatty(STDERR_FILENO) != 0), total_(total) {
    done_at_start_ = already;
  }
  void update(const CampaignTally& t, int running, double elapsed_s, const RunResult* finished) {
    if (!on_) {
      return;
    }
    const int done = t.pass + t.fail + t.error;
    const int new_done = done - done_at_start_;
    const double eta = new_done > 0 ? elapsed_s / new_done * (total_ - done) : std::numeric_limits<double>::quiet_NaN();
    char line[256];
    const int width = 30;
    const int filled = total_ > 0 ? done * width / total_ : width;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::snprintf(line, sizeof line, "[%s] %d/%d runs  %d pass  %d fail  %d error  %d running  ETA %s", bar.c_str(),
                  done, total_, t.pass, t.fail, t.error, running, eta_text(eta).c_str());
    if (tty_) {
      std::cerr << "\r" << line << std::flush;
    } else if (finished != nullptr) {
      std::cerr << line << "  (run " << finished->id << ": " << finished->status
                << (finished->status == "pass"
                        ? ""
                        : ", " + (finished->error.empty() && !finished->failures.empty() ? finished->failures.front()
                                                                                         : finished->error))
                << ")\n";
    }
  }
  void end() {
    if (on_ && tty_) {
      std::cerr << "\n";
    }
  }

 private:
  bool on_;
  bool tty_;
  int total_;
  int done_at_start_ = 0;
};

/// Quantile (nearest rank) of values; NaN when there are none.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(
      std::clamp(std::ceil(q * static_cast<double>(v.size())) - 1.0, 0.0, static_cast<double>(v.size() - 1)));
  return v[k];
}

nlohmann::json num_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// The campaign's statistics (campaign.json): pass rate, touchdown percentiles, causes.
nlohmann::json statistics(const Campaign& c, const std::vector<RunResult>& results, double wall_s, int jobs,
                          bool interrupted) {
  const CampaignTally t = tally(results);
  std::vector<double> vs, hs, miss, prop;
  std::map<std::string, int> causes;
  for (const RunResult& r : results) {
    if (r.touchdown.is_object()) {
      vs.push_back(r.touchdown.value("vertical_speed_mps", std::numeric_limits<double>::quiet_NaN()));
      hs.push_back(r.touchdown.value("horizontal_speed_mps", std::numeric_limits<double>::quiet_NaN()));
      miss.push_back(r.touchdown.value("miss_distance_m", std::numeric_limits<double>::quiet_NaN()));
      prop.push_back(r.touchdown.value("propellant_left_kg", std::numeric_limits<double>::quiet_NaN()));
    }
    if (r.status == "error") {
      ++causes["error: " + r.error.substr(0, r.error.find(':'))];
    }
    for (const auto& f : r.failures) {
      std::string cause = f.substr(0, std::min(f.find_first_of("=:"), f.size()));
      while (!cause.empty() && cause.back() == ' ') {
        cause.pop_back();
      }
      ++causes[cause];
    }
  }
  const double n = static_cast<double>(results.size());
  return {
      {"campaign", c.name},
      {"campaign_file", c.file},
      {"seed", c.seed},
      {"runs", results.size()},
      {"pass", t.pass},
      {"fail", t.fail},
      {"error", t.error},
      {"pass_rate", results.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.pass / n)},
      {"interrupted", interrupted},
      {"jobs", jobs},
      {"wall_time_s", wall_s},
      {"runs_per_minute", wall_s > 0 ? nlohmann::json(n / wall_s * 60.0) : nlohmann::json(nullptr)},
      {"touchdowns", vs.size()},
      {"vertical_speed_mps", {{"p50", num_or_null(quantile(vs, 0.5))}, {"p99", num_or_null(quantile(vs, 0.99))}}},
      {"horizontal_speed_mps", {{"p50", num_or_null(quantile(hs, 0.5))}, {"p99", num_or_null(quantile(hs, 0.99))}}},
      {"miss_distance_m", {{"p50", num_or_null(quantile(miss, 0.5))}, {"p99", num_or_null(quantile(miss, 0.99))}}},
      {"propellant_left_kg", {{"p1", num_or_null(quantile(prop, 0.01))}, {"p50", num_or_null(quantile(prop, 0.5))}}},
      {"causes", causes}};
}

/// The report's plots, drawn by gnuplot into SVG (none, with a warning, when it fails). The
/// touchdown plots only when some run touched down; against each swept field the vertical speed
/// at touchdown, or else the first limit's value (an open-loop sweep's trajectory error).
std::vector<std::pair<std::string, std::string>> draw_plots(const Campaign& c, const std::vector<RunResult>& results,
                                                            const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  const fs::path work = dir / "plots";
  fs::create_directories(work);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t touchdowns = 0;
  std::size_t limit_values = 0;
  std::string limit_name;
  // one data file: index, status (0 pass, 1 fail, 2 error), touchdown values, the first limit's
  // value, then the params
  {
    std::ofstream d(work / "runs.dat");
    d.precision(10);
    for (const RunResult& r : results) {
      const int st = r.status == "pass" ? 0 : r.status == "fail" ? 1 : 2;
      const auto v = [&](const char* k) {
        return r.touchdown.is_object() && r.touchdown.contains(k) && r.touchdown[k].is_number()
                   ? r.touchdown[k].get<double>()
                   : nan;
      };
      touchdowns += r.touchdown.is_object() ? 1 : 0;
      double limit_value = nan;
      if (r.limits.is_array() && !r.limits.empty() && r.limits[0].contains("value") &&
          r.limits[0]["value"].is_number()) {
        limit_value = r.limits[0]["value"].get<double>();
        limit_name = r.limits[0].value("name", "");
        ++limit_values;
      }
      d << r.index << " " << st << " " << v("downrange_error_m") << " " << v("crossrange_error_m") << " "
        << v("vertical_speed_mps") << " " << v("propellant_left_kg") << " " << limit_value;
      for (const Sweep& w : c.sweeps) {
        const auto it =
            std::find_if(r.params.begin(), r.params.end(), [&](const auto& p) { return p.first == w.field; });
        d << " " << (it == r.params.end() ? nan : it->second);
      }
      d << "\n";
    }
  }
  std::ostringstream g;
  g << "set terminal svg size 520,380 dynamic font 'sans,11' background rgb 'white'\n"
       "set datafile missing NaN\nset grid\nset key top right\n"
       "pc(s) = s == 0 ? 0x2e7d32 : (s == 1 ? 0xc62828 : 0xef6c00)\n";
  // paths relative to the plots folder, where gnuplot runs: nothing of --out in the script
  const std::string dat = "runs.dat";
  std::vector<std::pair<std::string, std::string>> plots;
  if (touchdowns > 0) {
    plots = {{"touchdown around the site", "dispersion.svg"},
             {"vertical speed at touchdown", "vertical_speed.svg"},
             {"propellant left at touchdown", "propellant.svg"}};
    g << "set output 'dispersion.svg'\n"
      << "set xlabel 'downrange error [m]'\nset ylabel 'crossrange error [m]'\nset size ratio -1\n"
      << "plot '" << dat << "' using 3:4:(pc($2)) with points pt 7 ps 0.6 lc rgb variable title 'runs (green pass, "
      << "red fail)', '-' using 1:2 with points pt 3 ps 2 lc rgb 'black' title 'site'\n0 0\ne\nset size noratio\n";
    const auto histogram = [&](const char* file, int col, const char* label) {
      g << "set output '" << file << "'\n"
        << "stats '" << dat << "' using " << col << " nooutput\n"
        << "bw = (STATS_max - STATS_min) > 0 ? (STATS_max - STATS_min) / 20.0 : 1.0\n"
        << "bin(x) = bw * floor(x / bw) + bw / 2\nset boxwidth bw * 0.9\nset style fill solid 0.6\n"
        << "set xlabel '" << label << "'\nset ylabel 'runs'\n"
        << "plot '" << dat << "' using (bin($" << col << ")):(1.0) smooth frequency with boxes lc rgb '#1565c0' "
        << "title ''\nset style fill empty\n";
    };
    histogram("vertical_speed.svg", 5, "vertical speed [m/s]");
    histogram("propellant.svg", 6, "propellant left [kg]");
  }
  const int ycol = touchdowns > 0 ? 5 : 7;
  const std::string ylabel = touchdowns > 0 ? "vertical speed at touchdown [m/s]" : limit_name;
  std::size_t k = 0;
  for (const Sweep& w : c.sweeps) {
    if (touchdowns == 0 && limit_values == 0) {
      break;  // nothing to plot against it
    }
    const std::string file = "sweep" + std::to_string(k) + ".svg";
    g << "set output '" << file << "'\nset xlabel '" << w.field << "'\nset ylabel '" << ylabel << "'\nplot '" << dat
      << "' using " << 8 + k << ":" << ycol << ":(pc($2)) with linespoints pt 7 ps 0.8 lc rgb "
      << "variable title 'runs (green pass, red fail)'\n";
    plots.emplace_back("outcome against " + w.field, file);
    ++k;
  }
  if (plots.empty()) {
    return out;
  }
  write_text(work / "plots.gp", g.str());
  const std::string cmd = "cd " + shell_word(work.string()) + " && gnuplot plots.gp > gnuplot.log 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "lunar-bench campaign: warning: the plots were not drawn (gnuplot exit " << rc << ", see "
              << (work / "gnuplot.log").string() << ")\n";
    return out;
  }
  for (const auto& [name, file] : plots) {
    std::string svg = read_text(work / file);
    const std::size_t at = svg.find("<svg");
    if (at != std::string::npos) {
      out.emplace_back(name, svg.substr(at));
    }
  }
  return out;
}

/// The bench command of one run: `lunar-bench run` of its scenario, writing into its folder;
/// domain is the DDS domain's word (a number, or the Slurm task's placeholder).
std::vector<std::string> bench_argv(const std::string& bench, const fs::path& d, const Campaign& c,
                                    const CampaignOptions& opts, const std::string& domain) {
  std::vector<std::string> argv = {bench,
                                   "run",
                                   (d / "scenario.yaml").string(),
                                   opts.inprocess ? "--inprocess" : "--lockstep",
                                   "--quiet",
                                   "--out",
                                   (d / "out").string(),
                                   "--json",
                                   (d / "run.json").string()};
  if (!opts.inprocess) {
    argv.insert(argv.end(), {"--no-live", "--domain", domain});
    if (!opts.profiles_file.empty()) {
      argv.insert(argv.end(), {"--profiles", opts.profiles_file});
    }
    if (opts.secure) {  // the campaign's folder, made or checked once before the first run
      argv.insert(argv.end(), {"--secure", "--security-dir", opts.security_dir});
    }
  }
  if (c.run_timeout_s > 0) {
    argv.insert(argv.end(), {"--timeout-s", std::to_string(c.run_timeout_s)});
  }
  return argv;
}

/// A command's exit code (128 + N for signal N, 255 when it could not start or did not end in
/// timeout_s and was killed) and what it printed.
struct CommandResult {
  int code = 255;
  std::string output;
};

/// A command's file on the PATH ("" when none).
std::string on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    const fs::path f = fs::path(d.empty() ? "." : d) / name;
    if (::access(f.c_str(), X_OK) == 0 && !fs::is_directory(f)) {
      return f.string();
    }
  }
  return "";
}

CommandResult run_command(std::vector<std::string> argv, const fs::path& log, double timeout_s) {
  CommandResult r;
  const std::string file = argv.front().find('/') == std::string::npos ? on_path(argv.front()) : argv.front();
  if (file.empty()) {
    r.output = argv.front() + ": not found on the PATH (Slurm's commands: deploy/setup.sh installs slurm-wlm)";
    return r;
  }
  argv.front() = file;
  std::string error;
  const pid_t pid = spawn_process(argv, log.string(), SpawnOptions{true, true}, error);
  if (pid < 0) {
    r.output = error;
    return r;
  }
  const auto t0 = Steady::now();
  int status = 0;
  while (true) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) {
      r.code = WIFEXITED(status) ? WEXITSTATUS(status) : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255);
      break;
    }
    if (w < 0) {
      r.output = std::string("waitpid: ") + std::strerror(errno);
      return r;
    }
    if (since_s(t0) > timeout_s) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.output = read_text(log) + " (" + argv.front() + " did not end in " +
                 std::to_string(static_cast<int>(timeout_s)) + " s: killed)";
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.output = read_text(log);
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == ' ')) {
    r.output.pop_back();
  }
  return r;
}

/// A one-line form of a command's output, for a message.
std::string one_line_of(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s.size() > 300 ? s.substr(0, 300) + "..." : s;
}

/// What flies a run's bench and reports its end: record(run index, exit code, error hint, wall s).
using RecordFn = std::function<RunResult(int, int, const std::string&, double)>;

/// The Slurm engine: the runs of queue as one job array (OUT/slurm/array.sh), submitted with
/// sbatch, watched with squeue (each run recorded as its task writes its end), what never ended
/// asked of scontrol. Returns whether it was interrupted (SIGINT/SIGTERM: the array is cancelled,
/// the runs it did not finish stay unrecorded for --resume). Throws std::runtime_error when the
/// array cannot be submitted.
bool fly_on_slurm(const Campaign& c, const std::vector<RunPlan>& plans, const std::deque<int>& queue,
                  const fs::path& out, const CampaignOptions& opts, const std::string& bench, ProgressBar& bar,
                  const std::function<CampaignTally()>& tally_now, const RecordFn& record) {
  const fs::path sdir = fs::absolute(out / "slurm");
  fs::create_directories(sdir);
  SlurmArraySpec spec;
  spec.campaign = c.name;
  spec.log_dir = sdir.string();
  spec.max_running = opts.jobs;
  spec.cpus_per_task = opts.slurm.cpus_per_task;
  spec.mem_mb = opts.slurm.mem_mb;
  spec.partition = opts.slurm.partition;
  spec.domain_base = opts.domain_base;
  spec.domain_span = 233 - opts.domain_base;
  std::vector<int> run_of_task;
  std::error_code ec;
  for (const int idx : queue) {
    const RunPlan& p = plans[static_cast<std::size_t>(idx)];
    const fs::path d = fs::absolute(out / "runs" / p.id);
    fs::remove_all(d / "out", ec);
    fs::remove(d / "run.json", ec);
    fs::remove(d / "slurm-task.txt", ec);
    SlurmTask t;
    t.run_id = p.id;
    t.run_dir = d.string();
    t.argv = bench_argv(bench, d, c, opts, kSlurmDomainWord);
    t.limit_s = hang_deadline_s(c, parse_scenario(p.scenario_yaml, (d / "scenario.yaml").string()), opts);
    spec.tasks.push_back(t);
    run_of_task.push_back(idx);
  }
  const fs::path script = sdir / "array.sh";
  write_text(script, slurm_array_script(spec));
  fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add, ec);

  std::vector<std::string> sbatch = {"sbatch", "--parsable"};
  sbatch.insert(sbatch.end(), opts.slurm.sbatch_args.begin(), opts.slurm.sbatch_args.end());
  sbatch.push_back(script.string());
  const CommandResult sub = run_command(sbatch, sdir / "sbatch.log", 120.0);
  const std::optional<std::string> job = sub.code == 0 ? parse_sbatch_job_id(sub.output) : std::nullopt;
  if (!job) {
    throw std::runtime_error("sbatch " + script.string() + " failed (exit " + std::to_string(sub.code) +
                             "): " + one_line_of(sub.output));
  }
  write_text(sdir / "job_id", *job + "\n");
  std::cerr << "campaign " << c.name << ": Slurm job " << *job << ", an array of " << spec.tasks.size() << " tasks ("
            << script.string() << ")\n";

  const auto t0 = Steady::now();
  std::vector<bool> recorded(spec.tasks.size(), false);
  bool interrupted = false;
  bool hard_cancel_sent = false;
  Steady::time_point cancel_at;
  bool squeue_failing = false;
  Steady::time_point squeue_failing_since = t0;
  std::string squeue_error;
  const auto scancel = [&](const std::vector<std::string>& options) {
    std::vector<std::string> args = {"scancel"};
    args.insert(args.end(), options.begin(), options.end());
    args.push_back(*job);
    const CommandResult r = run_command(args, sdir / "scancel.log", 60.0);
    if (r.code != 0) {
      std::cerr << "lunar-bench campaign: warning: scancel " << *job << " exit " << r.code << ": "
                << one_line_of(r.output) << "\n";
    }
  };
  SlurmQueue q;
  // a task's end, once its slurm-task.txt is there
  const auto gather = [&](std::size_t k) {
    if (recorded[k]) {
      return true;
    }
    const SlurmTask& t = spec.tasks[k];
    const std::optional<SlurmTaskEnd> end = parse_task_end(read_text(fs::path(t.run_dir) / "slurm-task.txt"));
    if (!end || end->job != *job || end->task != static_cast<int>(k)) {
      return false;  // none yet, or another array's (one given up on, still writing here)
    }
    const double wall_s = static_cast<double>(end->wall_ns) * 1e-9;
    std::string hint;
    const nlohmann::json flown = read_json(fs::path(t.run_dir) / "run.json");
    if (interrupted && !(flown.is_object() && flown.value("verdict", "") != "aborted")) {
      hint = "interrupted";  // stopped by the cancel (a run that ended by itself is reported)
    } else if ((end->exit_code == 124 || end->exit_code == 137) && wall_s >= t.limit_s) {
      hint = "hung: no end after " + std::to_string(static_cast<int>(t.limit_s)) + " s of wall time " +
             (opts.hang_after_s > 0 ? std::string("(--hang-after-s)") : "(the bench's own limit and its stopping)") +
             ": killed (Slurm task " + std::to_string(k) + " on " + end->node + ")";
    } else if (end->exit_code == 75) {
      hint = log_tail(fs::path(t.run_dir) / "bench.log", 1);
    }
    recorded[k] = true;
    const RunResult r = record(run_of_task[k], end->exit_code, hint, wall_s);
    bar.update(tally_now(), q.running, since_s(t0), &r);
    return true;
  };

  while (true) {
    if (g_interrupt.load() != 0 && !interrupted) {
      interrupted = true;
      cancel_at = Steady::now();
      std::cerr << "\nlunar-bench campaign: " << strsignal(g_interrupt.load()) << ": cancelling Slurm job " << *job
                << "; finished runs are reported, --resume flies the rest\n";
      scancel({"--state=PENDING"});
      scancel({"--full", "--signal=INT"});  // each running bench writes what it has, as Ctrl-C does
    }
    if (interrupted && !hard_cancel_sent && since_s(cancel_at) > 20.0) {
      hard_cancel_sent = true;
      scancel({});
    }
    if (interrupted && since_s(cancel_at) > 120.0) {
      std::cerr << "lunar-bench campaign: warning: Slurm job " << *job << " still in the queue 120 s after its "
                << "cancel; not waiting for it\n";
      break;
    }
    const CommandResult sq = run_command({"squeue", "-h", "-r", "-j", *job, "-o", "%K %T"}, sdir / "squeue.log", 60.0);
    bool left_queue = false;
    if (sq.code == 0) {
      squeue_failing = false;
      q = parse_squeue(sq.output);
      left_queue = q.empty();
    } else if (sq.output.find("Invalid job id") != std::string::npos) {
      left_queue = true;  // gone from the controller's memory: long finished
    } else {
      squeue_error = "squeue exit " + std::to_string(sq.code) + ": " + one_line_of(sq.output);
      if (!squeue_failing) {
        squeue_failing = true;
        squeue_failing_since = Steady::now();
        std::cerr << "lunar-bench campaign: warning: " << squeue_error << "; asking again\n";
      } else if (since_s(squeue_failing_since) > 300.0) {
        std::cerr << "lunar-bench campaign: the Slurm controller did not answer for 300 s (" << squeue_error
                  << "); cancelling job " << *job << "\n";
        scancel({});
        break;
      }
    }
    bool any = false;
    for (std::size_t k = 0; k < spec.tasks.size(); ++k) {
      any = (!recorded[k] && gather(k)) || any;
    }
    if (left_queue) {
      break;
    }
    if (!any) {
      bar.update(tally_now(), q.running, since_s(t0), nullptr);
    }
    // a first signal cuts the wait short; once cancelling, squeue is still asked at the poll's pace
    for (int i = 0; i < static_cast<int>(opts.slurm.poll_s / 0.05) && (interrupted || g_interrupt.load() == 0); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  // The tasks that never wrote their end: what Slurm says of them.
  for (std::size_t k = 0; k < spec.tasks.size(); ++k) {
    if (gather(k) || interrupted) {
      continue;
    }
    const std::string task_job = *job + "_" + std::to_string(k);
    const CommandResult sc = run_command({"scontrol", "-o", "show", "job", task_job}, sdir / "scontrol.log", 60.0);
    const std::optional<SlurmJobRecord> rec = sc.code == 0 ? parse_scontrol_job(sc.output) : std::nullopt;
    std::string why = "Slurm task " + std::to_string(k) + " (job " + task_job + ") ended without its bench's end: ";
    if (rec) {
      why += rec->state + ", reason " + rec->reason + ", exit " + rec->exit_code +
             (rec->node.empty() || rec->node == "(null)" ? std::string() : ", on " + rec->node);
    } else if (!squeue_error.empty()) {
      why += squeue_error;
    } else {
      why += "scontrol knows no more of it (" + one_line_of(sc.output) + ")";
    }
    why += "; its Slurm log ends: " + log_tail(sdir / ("task-" + std::to_string(k) + ".log"), 2);
    recorded[k] = true;
    const RunResult r = record(run_of_task[k], 255, why, 0.0);
    bar.update(tally_now(), 0, since_s(t0), &r);
  }
  return interrupted;
}

}  // namespace

int run_campaign(const CampaignOptions& given) {
  CampaignOptions opts = given;  // with --secure's folder resolved
  Campaign c;
  std::vector<RunPlan> plans;  // planned once, by the validation
  try {
    c = load_campaign(opts.campaign_file, &plans);
  } catch (const ConfigError& e) {
    std::cerr << "lunar-bench campaign: " << e.what() << "\n";
    return kExitBadInput;
  }
  const fs::path out = opts.out_dir.empty() ? fs::path("out") / "campaigns" / c.name : fs::path(opts.out_dir);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec || access(out.c_str(), W_OK) != 0) {
    std::cerr << "lunar-bench campaign: --out " << out.string() << ": cannot create or write the folder"
              << (ec ? ": " + ec.message() : std::string()) << "\n";
    return kExitBadInput;
  }
  if (opts.limit > 0 && static_cast<std::size_t>(opts.limit) < plans.size()) {
    std::cerr << "campaign " << c.name << ": --limit " << opts.limit << ": the first " << opts.limit << " of "
              << plans.size() << " runs\n";
    plans.resize(static_cast<std::size_t>(opts.limit));
  }
  const int jobs = opts.jobs > 0 ? opts.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (opts.engine == "local" && opts.domain_base + jobs - 1 > 232) {  // on Slurm the domains wrap
    std::cerr << "lunar-bench campaign: --domain-base " << opts.domain_base << " with --jobs " << jobs
              << ": domains up to " << opts.domain_base + jobs - 1 << ", beyond 232\n";
    return kExitBadInput;
  }

  // --resume keeps a finished flight only under the same security: a campaign is flown all plain or
  // all secured, never half and half without saying so. Checked before anything in OUT changes. (An
  // --inprocess campaign's runs fly without DDS: --secure is for its multi-process re-flights.)
  if (opts.resume) {
    const bool secure_runs = opts.secure && !opts.inprocess;
    for (const RunPlan& p : plans) {
      const fs::path d = out / "runs" / p.id;
      if (const nlohmann::json flown = read_json(d / "run.json"); read_json(d / "result.json").is_object() &&
                                                                  flown.is_object() &&
                                                                  flown.value("secure", false) != secure_runs) {
        std::cerr << "lunar-bench campaign: --resume: run " << p.id << " was flown "
                  << (secure_runs ? "without --secure; resume without it" : "with --secure; give --secure again")
                  << " (or fly the campaign into another --out)\n";
        return kExitBadInput;
      }
    }
  }

  // Every run's folder: its scenario (and flight overlay), checked whole before any run flies.
  std::vector<RunResult> results(plans.size());
  std::vector<bool> finished(plans.size(), false);
  int already = 0;
  for (const RunPlan& p : plans) {
    const fs::path d = out / "runs" / p.id;
    fs::create_directories(d);
    const fs::path sc_file = d / "scenario.yaml";
    const bool same = fs::exists(sc_file) && read_text(sc_file) == p.scenario_yaml &&
                      (p.flight_yaml.empty() || read_text(d / "flight.yaml") == p.flight_yaml);
    if (opts.resume && same) {
      const nlohmann::json r = read_json(d / "result.json");
      if (r.is_object()) {
        try {
          results[static_cast<std::size_t>(p.index)] = result_from_json(r);
          finished[static_cast<std::size_t>(p.index)] = true;
          ++already;
          continue;
        } catch (const nlohmann::json::exception&) {
          // a result that does not read: flown again
        }
      }
    }
    fs::remove(d / "result.json", ec);
    try {
      write_text(sc_file, p.scenario_yaml);
      if (!p.flight_yaml.empty()) {
        write_text(d / "flight.yaml", p.flight_yaml);
      }
    } catch (const std::exception& e) {
      std::cerr << "lunar-bench campaign: " << e.what() << "\n";
      return kExitServiceFailed;
    }
    try {
      const Scenario sc = load_scenario(sc_file.string());
      (void)load_flight_for(sc);
    } catch (const ConfigError& e) {
      std::cerr << "lunar-bench campaign: " << opts.campaign_file << ": run " << p.id << ": " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  if (opts.dry_run) {
    std::cout << "campaign " << c.name << ": " << plans.size() << " runs planned and checked in " << out.string()
              << "\n";
    return kExitOk;
  }
  if (opts.secure) {
    try {
      PosixLauncher launcher;
      opts.security_dir = prepare_security(opts.security_dir, out.string(), launcher);
    } catch (const ConfigError& e) {
      std::cerr << "lunar-bench campaign: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  const std::string bench = (fs::path(opts.bin_dir) / "lunar-bench").string();

  // The benches are our children to wait for, whatever the parent set SIGCHLD to.
  std::signal(SIGCHLD, SIG_DFL);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {};
  struct sigaction old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  std::deque<int> queue;
  for (const RunPlan& p : plans) {
    if (!finished[static_cast<std::size_t>(p.index)]) {
      queue.push_back(p.index);
    }
  }
  std::vector<RunResult> done_results;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    if (finished[i]) {
      done_results.push_back(results[i]);
    }
  }
  std::cerr << "campaign " << c.name << ": " << plans.size() << " runs (" << already << " done before, " << queue.size()
            << " to fly), "
            << (opts.engine == "slurm"
                    ? "on Slurm (" + (opts.jobs > 0 ? std::to_string(opts.jobs) : std::string("as many as it gives")) +
                          " at once)"
                    : std::to_string(jobs) + " at once")
            << ", out " << out.string() << "\n";
  ProgressBar bar(opts.progress, static_cast<int>(plans.size()), already);
  const auto t0 = Steady::now();
  std::vector<Job> running;
  std::vector<bool> slot_busy(static_cast<std::size_t>(jobs), false);
  bool interrupted = false;

  // Judges a run whose bench ended and writes its result.json.
  const RecordFn record = [&](int idx, int code, const std::string& runner_hint, double wall_s) {
    const RunPlan& p = plans[static_cast<std::size_t>(idx)];
    const fs::path d = out / "runs" / p.id;
    const nlohmann::json summary = read_json(d / "run.json");
    // the monitor's digest: of its newest complete segment when it was restarted mid-run
    std::string digest_file = "digest.json";
    if (summary.is_object() && summary.contains("recording_segments") && summary["recording_segments"].is_array()) {
      for (const auto& g : summary["recording_segments"]) {
        const int k = g.value("segment", 0);
        if (g.value("complete", false)) {
          digest_file = segment_file("digest", "json", k);
        }
      }
    }
    const nlohmann::json digest = read_json(d / "out" / digest_file);
    std::string hint = runner_hint;
    if (hint.empty() && code >= 128) {
      hint = "the bench died of signal " + std::to_string(code - 128) + " (" + strsignal(code - 128) +
             "); its log ends: " + log_tail(d / "bench.log", 3);
    } else if (hint.empty() && !summary.is_object()) {
      hint = "the bench exited " + std::to_string(code) +
             " without a run summary; its log ends: " + log_tail(d / "bench.log", 3);
    }
    RunResult r = judge_run(c, p, code, summary, digest, hint, wall_s);
    // what each service applied (out/applied/SERVICE.json): every parameter must have reached it
    nlohmann::json applied = nlohmann::json::object();
    for (const char* service : {"plant", "imu", "guidance"}) {
      const nlohmann::json a = read_json(d / "out" / "applied" / (std::string(service) + ".json"));
      if (a.is_object() && a.contains("values")) {
        applied[service] = a["values"];
      }
    }
    if (r.status != "error") {
      check_applied(p, applied, r);
    } else {
      r.applied = applied;
    }
    try {
      write_text(d / "result.json", result_to_json(r).dump(1) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "lunar-bench campaign: " << e.what() << "\n";
    }
    results[static_cast<std::size_t>(p.index)] = r;
    finished[static_cast<std::size_t>(p.index)] = true;
    done_results.push_back(r);
    return r;
  };
  const auto finish_job = [&](Job& j, int code) {
    const RunResult r = record(j.run, code, j.hint, since_s(j.started));
    slot_busy[static_cast<std::size_t>(j.slot)] = false;
    bar.update(tally(done_results), static_cast<int>(running.size()) - 1, since_s(t0), &r);
  };

  if (opts.engine == "slurm" && !queue.empty()) {
    try {
      interrupted = fly_on_slurm(
          c, plans, queue, out, opts, bench, bar, [&] { return tally(done_results); }, record);
    } catch (const std::invalid_argument& e) {  // the array cannot be made of these options (--out)
      std::cerr << "lunar-bench campaign: --engine slurm: " << e.what() << "\n";
      sigaction(SIGINT, &old_int, nullptr);
      sigaction(SIGTERM, &old_term, nullptr);
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "lunar-bench campaign: " << e.what() << "\n";
      sigaction(SIGINT, &old_int, nullptr);
      sigaction(SIGTERM, &old_term, nullptr);
      return kExitServiceFailed;
    }
    queue.clear();
  }
  while (!queue.empty() || !running.empty()) {
    if (g_interrupt.load() != 0 && !interrupted) {
      interrupted = true;
      std::cerr << "\nlunar-bench campaign: " << strsignal(g_interrupt.load()) << ": stopping " << running.size()
                << " running benches; finished runs are reported, --resume flies the rest\n";
      queue.clear();
      for (Job& j : running) {
        interrupt(j);
      }
    }
    while (!queue.empty() && static_cast<int>(running.size()) < jobs) {
      const int idx = queue.front();
      queue.pop_front();
      const RunPlan& p = plans[static_cast<std::size_t>(idx)];
      const fs::path d = out / "runs" / p.id;
      const int slot = static_cast<int>(std::find(slot_busy.begin(), slot_busy.end(), false) - slot_busy.begin());
      fs::remove_all(d / "out", ec);
      fs::remove(d / "run.json", ec);
      const std::vector<std::string> argv = bench_argv(bench, d, c, opts, std::to_string(opts.domain_base + slot));
      Job j;
      j.run = idx;
      j.slot = slot;
      j.started = Steady::now();
      const Scenario sc = parse_scenario(p.scenario_yaml, (d / "scenario.yaml").string());
      j.deadline_s = hang_deadline_s(c, sc, opts);
      std::string error;
      j.pid = spawn_group(argv, d / "bench.log", error);
      if (j.pid < 0) {
        j.hint = error;  // recorded as the run's error; the campaign goes on
        slot_busy[static_cast<std::size_t>(slot)] = true;
        running.push_back(j);
        finish_job(running.back(), 255);
        running.pop_back();
        continue;
      }
      slot_busy[static_cast<std::size_t>(slot)] = true;
      running.push_back(j);
    }
    bool any = false;
    for (std::size_t i = 0; i < running.size();) {
      Job& j = running[i];
      if (const std::optional<int> code = reap(j)) {
        finish_job(j, *code);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
        any = true;
        continue;
      }
      watchdog(j, opts.hang_after_s > 0);
      ++i;
    }
    if (!any) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  bar.end();

  // The reports, of what is finished (an interrupted campaign reports what it flew).
  std::vector<RunResult> reported;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    if (finished[i] && !(interrupted && results[i].error == "interrupted")) {
      reported.push_back(results[i]);
    }
  }
  if (interrupted) {
    for (std::size_t i = 0; i < plans.size(); ++i) {
      if (finished[i] && results[i].error == "interrupted") {
        fs::remove(out / "runs" / plans[i].id / "result.json", ec);  // --resume flies it again
      }
    }
  }
  // An in-process campaign: a sample of its runs flown again on the multi-process bench, one at a
  // time, which must land them the same to the last digit.
  std::vector<RunResult> refly;
  if (opts.inprocess && !interrupted && opts.refly > 0) {
    for (const std::size_t k : refly_sample(reported, opts.refly, c.seed)) {
      if (g_interrupt.load() != 0) {
        interrupted = true;
        break;
      }
      const RunResult& in = reported[k];
      const fs::path d = out / "runs" / in.id;
      const fs::path m = d / "multiprocess";
      fs::remove_all(m, ec);
      fs::create_directories(m, ec);
      std::vector<std::string> argv = {bench,
                                       "run",
                                       (d / "scenario.yaml").string(),
                                       "--lockstep",
                                       "--quiet",
                                       "--no-live",
                                       "--domain",
                                       std::to_string(opts.domain_base),
                                       "--out",
                                       (m / "out").string(),
                                       "--json",
                                       (m / "run.json").string()};
      if (!opts.profiles_file.empty()) {
        argv.insert(argv.end(), {"--profiles", opts.profiles_file});
      }
      if (opts.secure) {
        argv.insert(argv.end(), {"--secure", "--security-dir", opts.security_dir});
      }
      const Scenario sc = load_scenario((d / "scenario.yaml").string());
      Job j;
      j.started = Steady::now();
      j.deadline_s = hang_deadline_s(c, sc, opts);
      std::string error;
      j.pid = spawn_group(argv, m / "bench.log", error);
      int code = 255;
      if (j.pid > 0) {
        while (true) {
          if (const std::optional<int> ended = reap(j)) {
            code = *ended;
            break;
          }
          if (g_interrupt.load() != 0 && !j.term_sent) {
            interrupted = true;
            interrupt(j);
          }
          watchdog(j, opts.hang_after_s > 0);
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      }
      RunResult r = judge_refly(in, read_json(d / "run.json"), code, read_json(m / "run.json"), since_s(j.started));
      if (j.pid <= 0 || !j.hint.empty()) {
        r.status = "error";
        r.error = j.pid <= 0 ? error : j.hint;
      }
      std::cerr << "refly of run " << in.id << " on the multi-process bench: " << r.status
                << (r.status == "pass" ? ", the same touchdown"
                                       : ": " + (r.error.empty() ? r.failures.front() : r.error))
                << "\n";
      refly.push_back(r);
    }
  }
  const double wall_s = since_s(t0);
  try {
    write_text(out / "junit.xml", junit_xml(c, reported, wall_s, refly));
    write_text(out / "runs.csv", runs_csv(c, reported));
    write_text(out / "report.html", report_html(c, reported, draw_plots(c, reported, out), wall_s));
    nlohmann::json stats = statistics(c, reported, wall_s, jobs, interrupted);
    stats["mode"] = opts.inprocess ? "inprocess" : "lockstep";
    stats["engine"] = opts.engine;
    if (opts.engine == "slurm") {
      stats["jobs"] = opts.jobs > 0 ? nlohmann::json(opts.jobs) : nlohmann::json("as Slurm gives");
      const std::string job_id = read_text(out / "slurm" / "job_id");
      stats["slurm_job"] = job_id.substr(0, job_id.find('\n'));
    }
    stats["refly"] = nlohmann::json::array();
    for (const RunResult& r : refly) {
      stats["refly"].push_back({{"run", r.id}, {"status", r.status}, {"failures", r.failures}, {"error", r.error}});
    }
    write_text(out / "campaign.json", stats.dump(1) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "lunar-bench campaign: " << e.what() << "\n";
    return kExitServiceFailed;
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  const CampaignTally t = tally(reported);
  std::cout << "campaign " << c.name << ": " << reported.size() << " of " << plans.size() << " runs, " << t.pass
            << " passed, " << t.fail << " failed, " << t.error << " errors, in " << static_cast<int>(wall_s)
            << " s; reports in " << out.string() << " (junit.xml, runs.csv, report.html, campaign.json)\n";
  for (const RunResult& r : reported) {
    if (r.status != "pass") {
      std::cout << "  run " << r.id << " " << r.status << ": "
                << (r.status == "error"  ? r.error
                    : r.failures.empty() ? ""
                                         : r.failures.front())
                << "\n";
    }
  }
  if (interrupted) {
    return 130;
  }
  const CampaignTally tr = tally(refly);
  if (!refly.empty()) {
    std::cout << "  multi-process re-flights: " << refly.size() << ", " << tr.pass << " with the same touchdown\n";
  }
  return t.fail + t.error + tr.fail + tr.error == 0 ? kExitOk : kExitLimitFailed;
}

}  // namespace lunar::bench
