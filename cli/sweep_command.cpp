// `myxo sweep`: the local runner (default), --slurm (a job-array script), --collect, --task.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "myxo/executable.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/sweep.hpp"
#include "myxo/sweep_slurm.hpp"
#include "progress.hpp"

namespace fs = std::filesystem;

namespace myxo::cli {

namespace {

// --slurm: write the job-array script; --submit: and submit it.
int sweep_slurm(const SweepArgs& a, const SweepSpec& spec, const std::string& spec_path) {
  SlurmOptions o;
  o.partition = a.partition;
  o.time = a.time;
  o.myxo = executable_path();
  if (o.myxo.empty()) throw std::runtime_error("cannot read /proc/self/exe: the path the Slurm tasks run");
  o.spec_path = spec_path;
  o.scenarios = scenarios_dir();
  const SlurmScript sc = write_slurm_script(spec, a.out, o);
  std::printf("wrote %s: %zu array tasks, each --cpus-per-task=%d --mem=%ldM --time=%s\n", sc.path.c_str(), sc.tasks,
              sc.resources.cpus, sc.resources.mem_mb,
              a.time.empty() ? slurm_time_text(sc.resources.time_s).c_str() : a.time.c_str());
  const std::string collect = "myxo sweep " + spec_path + " --out " + a.out + " --collect";
  if (!a.submit) {
    std::printf("submit with: %s\nthen collect with: %s\n", sc.command.c_str(), collect.c_str());
    return 0;
  }
  const std::string id = submit_slurm_script(sc, a.out);
  std::printf("submitted job %s (%zu tasks); collect with: %s\n", id.c_str(), sc.tasks, collect.c_str());
  return 0;
}

int sweep_collect(const SweepArgs& a, const SweepSpec& spec) {
  const std::vector<SweepRow> rows = collect_sweep(spec, a.out);
  size_t failed = 0;
  std::vector<const SweepRow*> open;
  for (const SweepRow& r : rows) {
    if (!sweep_row_finished(r)) open.push_back(&r);
    else if (r.status != "complete") ++failed;
  }
  for (const SweepRow* r : open) std::fprintf(stderr, "myxo sweep: not finished: %s: %s\n", r->dir.c_str(), r->status.c_str());
  std::printf("wrote %s/table.csv (%zu runs: %zu complete, %zu failed, %zu not finished)\n", a.out.c_str(), rows.size(),
              rows.size() - failed - open.size(), failed, open.size());
  return failed + open.size() > 0 ? 1 : 0;
}

int sweep_task(const SweepArgs& a, const SweepSpec& spec) {
  install_interrupt_handler();
  const SweepRow r = run_sweep_task(spec, a.out, static_cast<size_t>(a.task));
  std::printf("task %d: %s: %s%s (final C = %.3f, %.0f s)\n", a.task, r.dir.c_str(), r.status.c_str(),
              r.skipped ? ", skipped" : "", r.final_alignment, r.wall_s);
  if (r.status == "interrupted") return interrupt_exit_code();
  return r.status == "complete" ? 0 : 1;
}

}  // namespace

int cmd_sweep(const SweepArgs& a) {
  const std::string spec_path = sweep_spec_path(a.spec);
  const SweepSpec spec = load_sweep(spec_path);
  if (a.slurm) return sweep_slurm(a, spec, spec_path);
  if (a.collect) return sweep_collect(a, spec);
  if (a.task >= 0) return sweep_task(a, spec);
  const std::string& out_dir = a.out;
  install_interrupt_handler();
  const size_t total = expand_sweep(spec, out_dir).size();
  size_t done = 0;
  std::vector<SweepRow> rows;
  try {
    rows = run_sweep(spec, out_dir, [&](const SweepRow& r) {
      ++done;
      std::printf("[%zu/%zu] %s: %s%s (final C = %.3f, %.0f s)\n", done, total, r.dir.c_str(), r.status.c_str(),
                  r.skipped ? ", skipped" : "", r.final_alignment, r.wall_s);
      std::fflush(stdout);
      if (interrupted()) throw Interrupted();
    });
  } catch (const Interrupted&) {
    std::fprintf(stderr, "myxo sweep: interrupted; finished runs are kept, running the sweep again resumes it\n");
    return interrupt_exit_code();
  }
  const auto failed = std::count_if(rows.begin(), rows.end(), [](const SweepRow& r) { return r.status.rfind("failed", 0) == 0; });
  std::printf("wrote %s/table.csv (%zu runs", out_dir.c_str(), rows.size());
  if (failed > 0) std::printf(", %ld failed: see the status column; a failed run is not run again until its directory is deleted", static_cast<long>(failed));
  std::printf(")\n");
  return failed > 0 ? 1 : 0;  // the other runs are finished; a script still learns that some are not
}

}  // namespace myxo::cli
