#include "produce_command.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "myxo/executable.hpp"
#include "myxo/gallery.hpp"
#include "myxo/produce.hpp"
#include "myxo/scenario.hpp"
#include "myxo/sweep_slurm.hpp"
#include "progress.hpp"

namespace myxo::cli {

namespace {

std::string self_exe(const char* argv0) {
  const std::string exe = executable_path();
  return exe.empty() ? std::filesystem::absolute(argv0).string() : exe;
}

void say(const std::string& s) {
  std::printf("%s\n", s.c_str());
  std::fflush(stdout);
}

int do_produce(ProduceOptions o, bool dry_run) {
  install_interrupt_handler();
  o.stop = [] { return interrupted(); };
  std::vector<ProduceRow> rows = plan_produce(o, say);
  if (interrupted()) {
    std::fprintf(stderr, "myxo produce: interrupted while planning; nothing run\n");
    return interrupt_exit_code();
  }
  double total = 0;
  say("produce: " + std::to_string(rows.size()) + " movie(s) into " + o.out_dir + ", " + std::to_string(o.jobs) +
      " at once:");
  for (const auto& r : rows) {
    if (r.status != "pending") {
      say("  " + r.name + ": " + r.status);
      continue;
    }
    total += r.estimate_s;
    char b[256];
    std::snprintf(b, sizeof b, "  %-12s %6d cells x %-2d %8.4g simulated min  estimate %-12s (%s)", r.name.c_str(),
                  r.cells, r.particles, r.duration_min, human_duration(r.estimate_s).c_str(), r.estimate_from.c_str());
    say(b);
  }
  say("estimated wall time: " + human_duration(total / std::max(1, std::min<int>(o.jobs, static_cast<int>(rows.size())))) +
      " (sum " + human_duration(total) + ")");
  if (dry_run) return 0;
  rows = run_produce(o, rows, say);
  merge_produce_table(o.out_dir, {});  // the table even when nothing ran
  int failed = 0, stopped = 0;
  for (const auto& r : rows) {
    failed += r.status.rfind("failed", 0) == 0;
    stopped += r.status == "interrupted" || r.status == "pending";
  }
  say("wrote " + o.out_dir + "/produce.csv, produce.md, produce.json (" + std::to_string(rows.size()) + " movies, " +
      std::to_string(failed) + " failed" + (stopped ? ", " + std::to_string(stopped) + " not finished" : "") + ")");
  if (interrupted()) return interrupt_exit_code();
  return failed > 0 ? 1 : 0;
}

int produce_slurm(const ProduceOptions& o, const SlurmOptions& so, bool submit) {
  const SlurmScript sc = write_produce_slurm_script(o, so);
  std::printf("wrote %s: %zu array tasks, each --cpus-per-task=%d --mem=%ldM --time=%s\n", sc.path.c_str(), sc.tasks,
              sc.resources.cpus, sc.resources.mem_mb,
              so.time.empty() ? slurm_time_text(sc.resources.time_s).c_str() : so.time.c_str());
  if (!submit) {
    std::printf("submit with: %s\nthen, when all are done: myxo gallery %s\n", sc.command.c_str(), o.out_dir.c_str());
    return 0;
  }
  const std::string id = submit_slurm_script(sc, o.out_dir);
  std::printf("submitted job %s (%zu tasks); when all are done: myxo gallery %s\n", id.c_str(), sc.tasks,
              o.out_dir.c_str());
  return 0;
}

}  // namespace

int produce_commands(CLI::App& app, int argc, char** argv) {
  static ProduceOptions o;
  static std::string gallery_dir;
  static bool dry_run = false;
  auto* p = app.add_subcommand("produce", "simulate, render (movie + poster) and analyse shipped scenarios into one "
                                          "folder with a table; resumes; exit 1 if a movie failed");
  p->add_option("names", o.patterns, "shipped names or globs as `myxo list` shows (default: every movie-*)");
  p->add_option("--out", o.out_dir, "output folder (one subfolder per movie)")->required();
  p->add_option("--jobs", o.jobs, "scenarios at once (threads split between them)")->capture_default_str()->check(CLI::Range(1, 64));
  p->add_option("--threads", o.threads, "threads in all (0: all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  p->add_option("--set", o.sets, "override a value in every scenario, section.key=value (repeatable)");
  p->add_option("--duration", o.duration_min, "simulated minutes of every scenario (default: each one's full length)")
      ->check(CLI::PositiveNumber);
  p->add_option("--calibrate", o.calibrate_s, "wall seconds at most of each estimate's calibration run (0: size model)")
      ->capture_default_str()->check(CLI::Range(0.0, 3600.0));
  p->add_option("--report-every", o.report_every_s, "seconds between progress lines")->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  p->add_flag("--dry-run", dry_run, "print the plan and the estimates (calibrating), run nothing");
  static SlurmOptions so;
  static bool slurm = false, submit = false;
  auto* sl = p->add_flag("--slurm", slurm, "run nothing: write OUT/produce.sbatch, a Slurm job array of one task per movie, and print how to submit it");
  p->add_option("--partition", so.partition, "with --slurm: the Slurm partition (default: the cluster's)")->needs(sl);
  p->add_option("--time", so.time, "with --slurm: time limit per task, Slurm's D-H:M:S forms (default: from the movie's size)")->needs(sl);
  p->add_flag("--submit", submit, "with --slurm: submit the script with sbatch and print the job id")->needs(sl);
  auto* g = app.add_subcommand("gallery", "write DIR/index.html: every movie produced in DIR, by chapter (static page)");
  g->add_option("dir", gallery_dir, "folder written by `myxo produce`")->required();
  if (argc < 2 || (std::strcmp(argv[1], "produce") != 0 && std::strcmp(argv[1], "gallery") != 0)) return -1;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "myxo: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    if (*p) {
      o.myxo_exe = self_exe(argv[0]);
      if (slurm) {
        so.myxo = o.myxo_exe;
        so.scenarios = scenarios_dir();
        return produce_slurm(o, so, submit);
      }
      return do_produce(o, dry_run);
    }
    const int n = write_gallery(gallery_dir);
    std::printf("wrote %s/index.html (%d produced movies)\n", gallery_dir.c_str(), n);
    return 0;
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "myxo: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "myxo: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "myxo: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace myxo::cli
