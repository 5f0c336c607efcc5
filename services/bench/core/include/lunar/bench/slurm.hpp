#pragma once
/// The Slurm engine of campaigns (`lunar-bench campaign --engine slurm`), its pure part: the job
/// array's batch script (one task per run, each a full bench on a DDS domain derived from the task
/// id), and the reading of what sbatch, scontrol and each task wrote. No processes, no clock
/// (campaign_runner submits, waits and gathers).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lunar::bench {

/// One task of the array: a run and the bench command that flies it.
struct SlurmTask {
  std::string run_id;   ///< "0042"
  std::string run_dir;  ///< absolute: the task writes bench.log and slurm-task.txt there
  /// The bench's command; a word equal to kSlurmDomainWord is replaced by the task's domain.
  std::vector<std::string> argv;
  double limit_s = 0.0;  ///< wall seconds after which the task kills its bench as hung
};

/// Where in SlurmTask::argv the task's DDS domain goes.
inline constexpr const char* kSlurmDomainWord = "{domain}";

/// s as one word of /bin/sh: in single quotes, each ' as '\''.
std::string shell_word(const std::string& s);

/// The job array, as `lunar-bench campaign` declares it.
struct SlurmArraySpec {
  std::string campaign;  ///< the campaign's name (the job's name is lunar-NAME)
  std::string log_dir;   ///< absolute: each task's Slurm output, task-K.log
  std::vector<SlurmTask> tasks;
  int max_running = 0;    ///< the array's throttle (%N), 0: none
  int cpus_per_task = 1;  ///< a lockstep bench keeps about one core busy
  int mem_mb = 1024;      ///< per task
  std::string partition;  ///< "" for the cluster's default
  /// Task k flies on domain domain_base + k % domain_span; two tasks of one domain on one node
  /// take turns (a lock file per domain in TMPDIR), so a wrap-around never joins two benches.
  int domain_base = 120;
  int domain_span = 113;
};

/// The sbatch script of the array: #SBATCH lines for the array, its resources (CPUs, memory, a
/// time limit from the longest task's limit), one case per task, the bench under `timeout`, and
/// the task's end written to RUN_DIR/slurm-task.txt ("exit=CODE wall_ns=NS node=HOST job=J
/// task=K"). Throws std::invalid_argument when the spec cannot make an array (no task, a bound
/// broken), naming the field.
std::string slurm_array_script(const SlurmArraySpec& spec);

/// The time limit of the array's tasks, whole minutes: the longest limit_s and a minute for the
/// bench's start and the task's end.
int slurm_time_limit_min(const std::vector<SlurmTask>& tasks);

/// The job id `sbatch --parsable` printed ("123" or "123;cluster"; the last such line, after any
/// warnings), nullopt when there is none.
std::optional<std::string> parse_sbatch_job_id(const std::string& out);

/// What a task wrote when its bench ended (slurm-task.txt), nullopt for a file that does not read.
struct SlurmTaskEnd {
  int exit_code = 0;  ///< the bench's (through timeout: 124 or 137 when it was killed as hung)
  std::int64_t wall_ns = 0;
  std::string node;
  std::string job;
  int task = -1;
};
std::optional<SlurmTaskEnd> parse_task_end(const std::string& text);

/// One job's record as `scontrol -o show job` prints it, the fields the runner reports.
struct SlurmJobRecord {
  std::string state;      ///< COMPLETED, FAILED, TIMEOUT, CANCELLED, NODE_FAIL, ...
  std::string reason;     ///< Reason=
  std::string exit_code;  ///< ExitCode= ("0:0": code, signal)
  std::string node;       ///< NodeList=
};
std::optional<SlurmJobRecord> parse_scontrol_job(const std::string& line);

/// The array's tasks still in the queue, from `squeue -h -r -j J -o '%K %T'` (task id and state
/// per line): how many run, and whether the array has left the queue (no line).
struct SlurmQueue {
  int pending = 0;
  int running = 0;
  int other = 0;  ///< completing, suspended, ...
  bool empty() const { return pending + running + other == 0; }
};
SlurmQueue parse_squeue(const std::string& out);

}  // namespace lunar::bench
