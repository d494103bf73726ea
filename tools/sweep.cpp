// Parameter sweeps: spec -> runs (cartesian product x seeds) -> worker threads running
// run_scenario + analyze_trajectory -> table.csv and a plot. The spec is read in sweep_spec.cpp,
// the table and the plot are written by sweep_table.cpp. Resume: a run directory whose
// summary says "complete" and whose analysis matches the spec's analysis options is re-read;
// one whose summary says "failed" (the run became unstable) is reported failed, not run again.
#include "myxo/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "myxo/analysis.hpp"
#include "myxo/analyze.hpp"
#include "myxo/h5md.hpp"
#include "myxo/output.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/run_lock.hpp"
#include "myxo/scenario.hpp"
#include "myxo/units.hpp"
#include "sweep_internal.hpp"

namespace myxo {
namespace fs = std::filesystem;

namespace sweep_detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string failed_status(std::string msg) {
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  return "failed: " + msg;
}

}  // namespace

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream b;
  b << in.rdbuf();
  return b.str();
}

// The scenario of one run: base + sets + axis values + seed, one thread.
Scenario run_scenario_of(const SweepSpec& spec, const std::vector<std::pair<std::string, std::string>>& values,
                         uint64_t seed) {
  Scenario s = load_scenario(spec.scenario);
  std::vector<std::string> a = spec.sets;
  for (const auto& [k, v] : values) a.push_back(k + "=" + v);
  a.push_back("seed=" + std::to_string(seed));
  apply_overrides(s, a);
  s.threads = 1;
  return s;
}

// ---------------------------------------------------------------- one run ---

// Fills the measures of a finished run from its files. The same code for fresh and skipped runs,
// so both give identical numbers.
void read_measures(SweepRow& row, const fs::path& dir, const std::string& orientation) {
  const nlohmann::json a = nlohmann::json::parse(read_text(dir / "analysis" / "analysis.json"));
  auto get = [&](const char* k) { return a.contains(k) && a[k].is_number() ? a[k].get<double>() : kNaN; };
  row.mean_alignment = get("mean_alignment");
  row.mean_speed_over_vb = get("mean_speed_over_vb");
  row.mean_max_cluster_size = get("mean_max_cluster_size");
  const FlailingPaths fp = flailing_paths((dir / "trajectory.h5").string(), a.at("options").value("skip_s", 0.0));
  row.s_lead = fp.s_lead_m;
  row.s_trail = fp.s_trail_m;
  row.flailing_ratio = fp.ratio;
  const nlohmann::json s = nlohmann::json::parse(read_text(dir / "summary.json"));
  row.wall_s = s.at("timing").at("wall_s").get<double>();
  const TrajectoryReader r((dir / "trajectory.h5").string());
  row.final_alignment = analysis::alignment(r.read(-1), orientation == "leading"
                                                            ? analysis::Orientation::LeadingSegment
                                                            : analysis::Orientation::PoleToPole);
}

// summary.json's status ("running", "complete", "failed") and error message; "" when unreadable.
std::pair<std::string, std::string> summary_status(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "summary.json", ec)) return {};
  try {
    const nlohmann::json s = nlohmann::json::parse(read_text(dir / "summary.json"));
    return {s.value("status", ""), s.value("error", "")};
  } catch (const std::exception&) {
    return {};
  }
}


void mark_failed(SweepRow& r, const std::string& msg) {
  r.status = failed_status(msg);
  r.final_alignment = r.mean_alignment = r.mean_speed_over_vb = r.mean_max_cluster_size = r.wall_s = kNaN;
  r.s_lead = r.s_trail = r.flailing_ratio = kNaN;
}

// True when analysis/analysis.json parses and was made with the spec's skip and orientation.
bool analysis_current(const fs::path& dir, const SweepSpec& spec) {
  std::error_code ec;
  const fs::path p = dir / "analysis" / "analysis.json";
  if (!fs::exists(p, ec)) return false;
  try {
    const nlohmann::json a = nlohmann::json::parse(read_text(p));
    const nlohmann::json& o = a.at("options");
    return o.at("orientation").get<std::string>() == orientation_name(spec.orientation) &&
           std::abs(o.at("skip_s").get<double>() - spec.skip_min * units::minute) <= 1e-9 * (1 + spec.skip_min * units::minute);
  } catch (const std::exception&) {
    return false;
  }
}

void run_one(const SweepSpec& spec, Job& job) {
  SweepRow& row = job.row;
  const fs::path dir = row.dir;
  const Scenario s = run_scenario_of(spec, job.values, row.seed);
  const RunLock lock(dir.string());  // like `myxo run`: no other run in this folder meanwhile
  const fs::path traj = dir / "trajectory.h5";
  std::error_code ec;

  // What is on disk: a trajectory of this very scenario, complete or with a checkpoint?
  bool complete = false, resume = false, failed = false;
  std::string error;
  if (fs::exists(traj, ec)) {
    std::string stored;
    bool checkpoint = false;
    int frames = 0;
    bool readable = true, at_end = false;
    try {
      const TrajectoryReader r(traj.string());
      stored = r.meta().scenario_text;
      checkpoint = r.has_checkpoint();
      frames = r.frames();
      // Every frame written but the summary not "complete" (killed in between): run_scenario
      // would resume with nothing left to do and never mark the summary, so start again.
      at_end = frames > 0 && r.times().back() >= s.output.duration * (1 - 1e-12);
    } catch (const std::exception&) {
      readable = false;  // e.g. killed while the file was created: start again
    }
    if (readable && stored != s.resolved_toml)
      throw std::runtime_error(traj.string() +
                               ": was written by a different scenario (changed base scenario or set?); delete "
                               "the run directory or use another output directory");
    const auto [status, message] = readable ? summary_status(dir) : std::pair<std::string, std::string>{};
    complete = frames > 0 && status == "complete";
    failed = status == "failed";  // unstable: would fail again the same way (same scenario and seed)
    error = message.empty() ? "summary.json: status \"failed\"" : message;
    resume = readable && !complete && !failed && checkpoint && !at_end;
    if (!complete && !failed && !resume) {
      fs::remove(traj, ec);
      fs::remove(dir / "summary.json", ec);
    }
  }

  if (failed) {  // finished with a failure: kept, not run again until its directory is deleted
    mark_failed(row, error);
    row.skipped = true;
    return;
  }
  if (complete && analysis_current(dir, spec)) {
    read_measures(row, dir, spec.orientation);
    row.skipped = true;
    row.status = "complete";
    return;
  }
  if (!complete) {
    fs::remove_all(dir / "analysis", ec);  // analysis of an older, unfinished trajectory
    RunOptions opt;
    opt.scenario_copy = (dir / "scenario.toml").string();
    opt.trajectory = traj.string();
    opt.summary = (dir / "summary.json").string();
    opt.resume = resume;
    opt.needs.velocity = true;  // for the mean speed
    run_scenario(s, opt);
  }
  analysis::AnalyzeOptions ao;
  ao.orientation = spec.orientation == "leading" ? analysis::Orientation::LeadingSegment
                                                 : analysis::Orientation::PoleToPole;
  ao.skip_s = spec.skip_min * units::minute;
  ao.out_dir = (dir / "analysis").string();
  ao.plots = false;
  ao.v_b = s.model.cell.v_b;
  fs::create_directories(ao.out_dir);
  analysis::analyze_trajectory(traj.string(), ao);
  read_measures(row, dir, spec.orientation);
  row.status = "complete";
}

std::vector<Job> checked_jobs(const SweepSpec& spec, const std::string& out_dir) {
  check_sweep(spec);
  std::vector<Job> jobs = expand_jobs(spec, out_dir);
  std::set<std::string> dirs;  // distinct directories (sanitising could in principle merge two names)
  for (const Job& j : jobs)
    if (!dirs.insert(j.row.dir).second) throw ScenarioError("<sweep>: two runs map to the directory " + j.row.dir);
  return jobs;
}

}  // namespace sweep_detail

using namespace sweep_detail;

// -------------------------------------------------------------------- run ---

std::vector<SweepRow> run_sweep(const SweepSpec& spec, const std::string& out_dir,
                                std::function<void(const SweepRow&)> on_done) {
  std::vector<Job> jobs = checked_jobs(spec, out_dir);
  const RunLock lock(out_dir);  // one sweep per folder (table.csv); each run locks its own folder too
  const fs::path table = fs::path(out_dir) / "table.csv";
  std::mutex mu;
  output::write_file_atomic(table.string(), table_text(spec, jobs));

  unsigned hw = std::thread::hardware_concurrency();
  size_t workers = spec.parallel > 0 ? static_cast<size_t>(spec.parallel) : (hw ? hw : 1);
  workers = std::max<size_t>(1, std::min(workers, jobs.size()));
  std::atomic<size_t> next{0};
  std::exception_ptr callback_error;  // on_done threw: stop handing out runs, rethrow after join
  auto work = [&] {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      Job job = jobs[i];  // a private copy: table_text reads jobs under mu meanwhile
      try {
        run_one(spec, job);
      } catch (const RunInterrupted&) {  // a signal: resumable, not a failure
        job.row.status = "interrupted";
        job.row.skipped = false;
      } catch (const std::exception& e) {
        mark_failed(job.row, e.what());
        job.row.skipped = false;
      }
      std::lock_guard<std::mutex> lock(mu);
      jobs[i].row = job.row;
      try {
        output::write_file_atomic(table.string(), table_text(spec, jobs));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "myxo sweep: %s\n", e.what());
      }
      if (on_done && !callback_error) {
        try {
          on_done(jobs[i].row);
        } catch (...) {
          callback_error = std::current_exception();
          next = jobs.size();
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();

  output::write_file_atomic(table.string(), table_text(spec, jobs));
  plot_sweep(spec, jobs, out_dir);
  std::vector<SweepRow> rows;
  for (Job& j : jobs) rows.push_back(std::move(j.row));
  if (callback_error) std::rethrow_exception(callback_error);
  return rows;
}

}  // namespace myxo
