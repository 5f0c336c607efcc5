#include "lunar/bench/slurm.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lunar::bench {
namespace {

namespace fs = std::filesystem;

SlurmArraySpec two_tasks() {
  SlurmArraySpec s;
  s.campaign = "smoke";
  s.log_dir = "/shared/out/slurm";
  s.max_running = 4;
  s.cpus_per_task = 2;
  s.mem_mb = 1500;
  s.partition = "bench";
  s.domain_base = 200;
  s.domain_span = 33;
  s.tasks = {{"0000", "/shared/out/runs/0000", {"/opt/lunar-bench", "run", "--domain", kSlurmDomainWord}, 300.0},
             {"0001", "/shared/out/runs/it's", {"/opt/lunar-bench", "run", "--domain", kSlurmDomainWord}, 1210.5}};
  return s;
}

TEST(SlurmTest, TheArrayDeclaresItsTasksAndTheirResources) {
  const std::string s = slurm_array_script(two_tasks());
  EXPECT_EQ(s.rfind("#!/bin/sh\n", 0), 0u);
  for (const char* line :
       {"#SBATCH --job-name=lunar-smoke\n", "#SBATCH --array=0-1%4\n", "#SBATCH --ntasks=1\n",
        "#SBATCH --cpus-per-task=2\n", "#SBATCH --mem=1500M\n", "#SBATCH --partition=bench\n",
        "#SBATCH --output=/shared/out/slurm/task-%a.log\n",
        // the longest limit (1210.5 s), timeout's 10 s and a minute: 22 minutes
        "#SBATCH --time=22\n", "domain=$((200 + k % 33))\n", "set -- '/opt/lunar-bench' 'run' '--domain' \"$domain\"\n",
        "run='/shared/out/runs/it'\\''s'\n", "limit_s=1211\n", "timeout -k 10 \"$limit_s\" \"$@\""}) {
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  }
  // the domain's lock only where a task flies on a domain
  EXPECT_NE(s.find("flock -w"), std::string::npos);
  SlurmArraySpec inproc = two_tasks();
  for (SlurmTask& t : inproc.tasks) {
    t.argv = {"/opt/lunar-bench", "run", "--inprocess"};
  }
  inproc.max_running = 0;
  inproc.partition.clear();
  const std::string i = slurm_array_script(inproc);
  EXPECT_EQ(i.find("flock"), std::string::npos);
  EXPECT_NE(i.find("#SBATCH --array=0-1\n"), std::string::npos);
  EXPECT_EQ(i.find("--partition"), std::string::npos);
}

TEST(SlurmTest, AnArrayThatCannotBeIsRefusedNamingTheField) {
  const auto error_of = [](const SlurmArraySpec& s) {
    try {
      (void)slurm_array_script(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  SlurmArraySpec s = two_tasks();
  s.tasks.clear();
  EXPECT_NE(error_of(s).find("tasks: none"), std::string::npos);
  s = two_tasks();
  s.cpus_per_task = 0;
  EXPECT_NE(error_of(s).find("cpus_per_task = 0: must be in [1, 1024]"), std::string::npos);
  s = two_tasks();
  s.domain_base = 220;
  EXPECT_NE(error_of(s).find("domains 220 + [0, 33): must lie in [0, 232]"), std::string::npos);
  s = two_tasks();
  s.log_dir = "relative/slurm";
  EXPECT_NE(error_of(s).find("log_dir = relative/slurm: must be an absolute path"), std::string::npos);
  s.log_dir = "/my campaigns/slurm";  // an #SBATCH line splits at blanks
  EXPECT_NE(error_of(s).find("log_dir = /my campaigns/slurm: must be an absolute path of one line, without %, blanks"),
            std::string::npos);
  s = two_tasks();
  s.partition = "a b";
  EXPECT_NE(error_of(s).find("partition = a b: must be one word"), std::string::npos);
  s = two_tasks();
  s.tasks[1].argv.push_back("two\nlines");
  EXPECT_NE(error_of(s).find("tasks[1].argv: a word of more than one line"), std::string::npos);
  s = two_tasks();
  s.tasks[0].limit_s = 0.5;
  EXPECT_NE(error_of(s).find("tasks[0].limit_s = 0.5"), std::string::npos);
}

/// The script run by /bin/sh as Slurm would run task 1 of it, with `timeout` and the bench
/// replaced by real commands: it runs the task's command, on its domain, and writes its end.
TEST(SlurmTest, ATaskRunsItsCommandAndWritesItsEnd) {
  const fs::path dir = fs::temp_directory_path() / ("slurm_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "run0");
  fs::create_directories(dir / "run1");
  SlurmArraySpec s;
  s.campaign = "t";
  s.log_dir = dir.string();
  s.domain_base = 150;
  s.domain_span = 2;
  s.tasks = {{"0000", (dir / "run0").string(), {"/bin/sh", "-c", "exit 9"}, 5.0},
             {"0001", (dir / "run1").string(), {"/bin/sh", "-c", "echo flying on $0; exit 3", kSlurmDomainWord}, 5.0}};
  { std::ofstream(dir / "array.sh") << slurm_array_script(s); }
  const std::string cmd = "cd " + dir.string() + " && TMPDIR=" + dir.string() +
                          " SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_JOB_ID=77 /bin/sh array.sh";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 3);  // the task's exit is its bench's
  std::stringstream log;
  log << std::ifstream(dir / "run1" / "bench.log").rdbuf();
  EXPECT_EQ(log.str(), "flying on 151\n");  // domain 150 + 1 % 2
  EXPECT_TRUE(fs::exists(dir / "lunar-bench-domain-151.lock"));
  std::stringstream end_text;
  end_text << std::ifstream(dir / "run1" / "slurm-task.txt").rdbuf();
  const std::optional<SlurmTaskEnd> end = parse_task_end(end_text.str());
  ASSERT_TRUE(end.has_value()) << end_text.str();
  EXPECT_EQ(end->exit_code, 3);
  EXPECT_EQ(end->job, "77");
  EXPECT_EQ(end->task, 1);
  EXPECT_GT(end->wall_ns, 0);
  EXPECT_LT(end->wall_ns, 5'000'000'000);
  EXPECT_FALSE(end->node.empty());
  EXPECT_FALSE(fs::exists(dir / "run0" / "slurm-task.txt"));  // task 0 did not run
  // a task id the array does not have
  const int bad =
      std::system(("cd " + dir.string() + " && SLURM_ARRAY_TASK_ID=2 /bin/sh array.sh 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(bad), 2);
  fs::remove_all(dir);
}

TEST(SlurmTest, WhatSlurmPrintsReads) {
  EXPECT_EQ(parse_sbatch_job_id("123\n"), "123");
  EXPECT_EQ(parse_sbatch_job_id("4567;lunartest\n"), "4567");
  // stderr shares the log: a warning printed before the id
  EXPECT_EQ(parse_sbatch_job_id("sbatch: warning: can't honor --ntasks-per-node set to 2\n890\n"), "890");
  EXPECT_FALSE(parse_sbatch_job_id("sbatch: error: Batch job submission failed: Invalid partition name specified\n"));
  EXPECT_FALSE(parse_sbatch_job_id(""));

  const auto e = parse_task_end("exit=124 wall_ns=302000000000 node=vm job=12 task=3\n");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->exit_code, 124);
  EXPECT_EQ(e->wall_ns, 302000000000);
  EXPECT_EQ(e->node, "vm");
  EXPECT_EQ(e->task, 3);
  EXPECT_FALSE(parse_task_end("exit=1"));              // no wall time: written halfway
  EXPECT_FALSE(parse_task_end("exit=x wall_ns=1"));    // not a number
  EXPECT_FALSE(parse_task_end("exit=300 wall_ns=1"));  // not an exit code
  EXPECT_FALSE(parse_task_end(""));

  const auto r = parse_scontrol_job(
      "JobId=14 ArrayJobId=12 ArrayTaskId=2 JobName=lunar-smoke UserId=root(0) JobState=TIMEOUT Reason=TimeLimit "
      "Dependency=(null) ExitCode=0:15 NodeList=vm BatchHost=vm");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->state, "TIMEOUT");
  EXPECT_EQ(r->reason, "TimeLimit");
  EXPECT_EQ(r->exit_code, "0:15");
  EXPECT_EQ(r->node, "vm");
  EXPECT_FALSE(parse_scontrol_job("slurm_load_jobs error: Invalid job id specified"));

  const SlurmQueue q = parse_squeue("0 RUNNING\n1 RUNNING\n2 PENDING\n3 PENDING\n4 COMPLETING\n");
  EXPECT_EQ(q.running, 2);
  EXPECT_EQ(q.pending, 2);
  EXPECT_EQ(q.other, 1);
  EXPECT_FALSE(q.empty());
  EXPECT_TRUE(parse_squeue("").empty());
}

}  // namespace
}  // namespace lunar::bench
