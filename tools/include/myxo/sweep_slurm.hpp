#pragma once
// Sweeps on a Slurm cluster: an sbatch job-array script with one array task per run, the task
// itself (one run of the sweep, the local runner's own code), and the collection of the finished
// runs into the local runner's table and plot. docs/MODEL.md D60-D63 state the decisions.
#include <cstddef>
#include <string>
#include <vector>

#include "myxo/scenario.hpp"
#include "myxo/sweep.hpp"

namespace myxo {

// Resource request of one run (docs/MODEL.md D61). The rule, for P = cells x particles per cell,
// F = stored frames and D = simulated minutes:
//   cpus    = the run's threads (1 in a sweep)
//   mem_mb  = 256 + ceil(P * (4096 + 64 F) / 2^20), rounded up to a multiple of 64 MiB
//   time_s  = max(600, 3 * 5e-3 s * P * D / cpus), rounded up to whole minutes
struct SlurmResources {
  int cpus = 1;
  long mem_mb = 0;
  long time_s = 0;
};
SlurmResources slurm_resources(const Scenario& s);

// Slurm's time text of seconds: "D-HH:MM:SS".
std::string slurm_time_text(long seconds);

// Throws std::invalid_argument (one line, naming the option and the allowed forms) unless `t`
// is a Slurm time limit: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S (digits).
void check_slurm_time(const std::string& t);

struct SlurmOptions {
  std::string partition;   // "" = the cluster's default partition
  std::string time;        // "" = derived by slurm_resources (the largest run); else Slurm's text
  std::string myxo;        // the myxo executable the tasks call (absolute path)
  std::string spec_path;   // the spec file the tasks read (made absolute)
  std::string scenarios;   // MYXO_SCENARIOS for the tasks ("" = leave the environment alone)
};

// The job-array script around `command` (which may use $SLURM_ARRAY_TASK_ID): the #SBATCH
// lines of `r` (or o.time), `tasks` array tasks, logs in log_dir/task-%a.log, `comment` lines
// (each starting with "# ") before them. Writes `path` (executable) atomically.
void write_sbatch(const std::string& path, const std::string& job_name, const std::string& comment, size_t tasks,
                  const SlurmResources& r, const std::string& log_dir, const std::string& body,
                  const SlurmOptions& o);

// Throws std::invalid_argument for a bad --time or --partition, or no myxo executable.
void check_slurm_options(const SlurmOptions& o);

// A single-quoted shell word.
std::string shell_word(const std::string& s);

struct SlurmScript {
  std::string path;        // out_dir/sweep.sbatch
  std::string command;     // the sbatch command line to submit it
  size_t tasks = 0;        // array tasks (= runs)
  SlurmResources resources;  // what the script requests (the largest run's)
};

// Writes out_dir/sweep.sbatch (and creates out_dir/slurm/ for the task logs): an array of one
// task per run of the spec in table order; task i runs
//   myxo sweep SPEC --out OUT --task i
// which is the local runner's code for run i (resumes from its checkpoint when requeued).
// Throws ScenarioError when the spec is bad, std::invalid_argument for bad options.
SlurmScript write_slurm_script(const SweepSpec& spec, const std::string& out_dir, const SlurmOptions& o);

// `myxo produce --slurm` (tools/produce_slurm.cpp): out_dir/produce.sbatch, one array task per
// movie that `myxo produce` would make (natural order); task i runs `myxo produce NAME_i --out OUT
// --jobs 1 --calibrate 0` with the same --set, --duration and --threads, so it resumes a run
// (`myxo run --resume`) and skips finished steps like a local produce. Requests: slurm_resources
// of the largest movie with cpus = the given threads (default 1), plus 256 MiB for the renderer.
struct ProduceOptions;
SlurmScript write_produce_slurm_script(const ProduceOptions& p, const SlurmOptions& o);

// Runs `sbatch --parsable SCRIPT`, returns the job id; appends it to out_dir/slurm/jobs.txt.
// Throws std::runtime_error with sbatch's message when sbatch is missing or refuses.
std::string submit_slurm_script(const SlurmScript& script, const std::string& out_dir);

// One run of the sweep (index in table order): exactly what run_sweep does for that row, without
// touching table.csv (collect writes it). The row's status is "complete", "failed: ..." or
// "interrupted". Throws std::invalid_argument when index is out of range.
SweepRow run_sweep_task(const SweepSpec& spec, const std::string& out_dir, size_t index);

// Reads every run of the spec from out_dir without running anything, writes table.csv and the
// plot as run_sweep does, and returns the rows in spec order. Rows of finished runs are re-read
// (skipped = true, as a second local call gives); a run that is not finished has NaN measures
// and one of the states "not started", "running", "interrupted", "error: ...", "not analysed".
std::vector<SweepRow> collect_sweep(const SweepSpec& spec, const std::string& out_dir);

// True for a row's status that is finished: "complete" or "failed: ...".
bool sweep_row_finished(const SweepRow& r);

}  // namespace myxo
