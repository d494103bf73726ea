// A Slurm array task (one run of a sweep, the local runner's code) and the collection of a sweep's
// finished runs into table.csv and the plot without running anything (myxo/sweep_slurm.hpp).
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>

#include "myxo/h5md.hpp"
#include "myxo/output.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/run_lock.hpp"
#include "myxo/sweep_slurm.hpp"
#include "sweep_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;
using namespace sweep_detail;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void unfinished(SweepRow& r, const std::string& state) {
  r.status = state;
  r.skipped = false;
  r.final_alignment = r.mean_alignment = r.mean_speed_over_vb = r.mean_max_cluster_size = r.wall_s = kNaN;
  r.s_lead = r.s_trail = r.flailing_ratio = kNaN;
}

// The state of one run from its files alone; a finished run's measures are read.
void collect_one(const SweepSpec& spec, Job& job) {
  SweepRow& row = job.row;
  const fs::path dir = row.dir, traj = dir / "trajectory.h5";
  std::error_code ec;
  if (!fs::exists(traj, ec)) return unfinished(row, fs::exists(dir / "summary.json", ec) ? "running" : "not started");
  std::string stored;
  int frames = 0;
  try {
    const TrajectoryReader r(traj.string());
    stored = r.meta().scenario_text;
    frames = r.frames();
  } catch (const std::exception&) {
    return unfinished(row, "running");  // e.g. being created, or killed while it was: a rerun starts again
  }
  if (stored != run_scenario_of(spec, job.values, row.seed).resolved_toml) {
    mark_failed(row, traj.string() + ": was written by a different scenario (changed base scenario or set?)");
    return;
  }
  const auto [status, message] = summary_status(dir);
  if (status == "failed") {  // unstable: finished with that failure, as the local runner reports it
    mark_failed(row, message.empty() ? "summary.json: status \"failed\"" : message);
    row.skipped = true;
    return;
  }
  if (status == "complete" && frames > 0) {
    if (!analysis_current(dir, spec)) return unfinished(row, "not analysed");
    read_measures(row, dir, spec.orientation);
    row.skipped = true;
    row.status = "complete";
    return;
  }
  if (status == "error" || status == "interrupted") return unfinished(row, message.empty() ? status : status + ": " + message);
  unfinished(row, "running");  // "running", or killed while running (a rerun resumes it)
}

}  // namespace

bool sweep_row_finished(const SweepRow& r) { return r.status == "complete" || r.status.rfind("failed", 0) == 0; }

SweepRow run_sweep_task(const SweepSpec& spec, const std::string& out_dir, size_t index) {
  std::vector<Job> jobs = checked_jobs(spec, out_dir);
  if (index >= jobs.size())
    throw std::invalid_argument("sweep: --task: " + std::to_string(index) + " is out of range; allowed: 0 to " +
                                std::to_string(jobs.size() - 1) + " (the spec has " + std::to_string(jobs.size()) +
                                " runs)");
  Job& job = jobs[index];
  try {
    run_one(spec, job);
  } catch (const RunInterrupted&) {  // a signal (Slurm's time limit, preemption): resumable
    job.row.status = "interrupted";
    job.row.skipped = false;
  } catch (const std::exception& e) {
    mark_failed(job.row, e.what());
    job.row.skipped = false;
  }
  return job.row;
}

std::vector<SweepRow> collect_sweep(const SweepSpec& spec, const std::string& out_dir) {
  std::vector<Job> jobs = checked_jobs(spec, out_dir);
  const RunLock lock(out_dir);  // not while a local sweep writes table.csv here
  for (Job& j : jobs) {
    try {
      collect_one(spec, j);
    } catch (const std::exception& e) {
      mark_failed(j.row, e.what());
      j.row.skipped = false;
    }
  }
  output::write_file_atomic((fs::path(out_dir) / "table.csv").string(), table_text(spec, jobs));
  plot_sweep(spec, jobs, out_dir);
  std::vector<SweepRow> rows;
  for (Job& j : jobs) rows.push_back(std::move(j.row));
  return rows;
}

}  // namespace myxo
