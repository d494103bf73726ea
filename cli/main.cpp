// myxo: headless simulator and movie generator for gliding myxobacteria.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "produce_command.hpp"
#include "myxo/input_file.hpp"
#include "myxo/scenario.hpp"

namespace {

void add_scenario_args(CLI::App* cmd, myxo::cli::ScenarioArgs& a) {
  cmd->add_option("scenario", a.scenario, "scenario file or shipped name (see `myxo list`)")->capture_default_str();
  cmd->add_option("--set", a.sets, "override a scenario value, section.key=value in the file's units (repeatable)");
  cmd->add_option("--threads", a.threads, "worker threads (0: all cores; default: the scenario's)");
}

// A finite number in [lo, hi] (> lo when lo_open): CLI::Range lets NaN through.
CLI::Validator real_in(double lo, double hi, bool lo_open, const std::string& text) {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        double x = 0;
        size_t used = 0;
        try {
          x = std::stod(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        const bool ok = used == v.size() && std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi;
        return ok ? std::string() : "'" + v + "' is out of range; allowed: " + text;
      },
      text);
}

void add_render_args(CLI::App* cmd, myxo::cli::RenderArgs& r) {
  cmd->add_option("--colouring", r.colouring, "plain | speed | strain | cluster | orientation (default: the scenario's)");
  cmd->add_option("--view", r.view, "top | perspective | front (default: the scenario's output.view)");
  cmd->add_option("--samples", r.samples, "multisample antialiasing samples (1-4; perspective and front views; every edge is antialiased in the shaders already, so more only costs time)")->capture_default_str()->check(CLI::Range(1, 4));
  cmd->add_flag("--no-furniture", r.no_furniture, "no time stamp, scale bar, colour bar or title");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"myxo: simulate gliding myxobacteria (mass-spring rods) and make movies, headless"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "myxo 0.1.0");

  myxo::cli::ScenarioArgs run_args, movie_args;
  myxo::cli::RenderArgs movie_render, render_render;
  std::string run_out = "out", movie_out, movie_traj, render_in, render_out;
  bool resume = false, overwrite = false, no_velocity = false;
  double render_fps = 0, still = -1, ka = 0, length = 5.0, width = 0.5, k_linear = 1e-2;
  int particles = 10;

  auto* run = app.add_subcommand("run", "simulate a scenario: trajectory.h5 + summary.json in --out");
  add_scenario_args(run, run_args);
  run->add_option("--out", run_out, "output directory")->capture_default_str();
  run->add_flag("--resume", resume, "continue an interrupted run from its trajectory's last checkpoint");
  run->add_flag("--overwrite", overwrite, "run again in a folder holding a finished (complete or failed) run");
  run->add_flag("--no-velocity", no_velocity, "do not store particle velocities (smaller file; no speed colouring)");

  auto* movie = app.add_subcommand("movie", "simulate and render in one pass to a movie (.mp4, .avi or png%05d)");
  add_scenario_args(movie, movie_args);
  add_render_args(movie, movie_render);
  movie->add_option("--out", movie_out, "movie file (default: <scenario>.mp4)");
  movie->add_option("--trajectory", movie_traj, "also write the trajectory to this .h5 file");

  auto* render = app.add_subcommand("render", "render a trajectory file to a movie, or one frame to PNG");
  render->add_option("trajectory", render_in, "H5MD trajectory written by myxo")->required()->check(CLI::ExistingFile);
  add_render_args(render, render_render);
  render->add_option("--out", render_out, "movie file, or PNG with --frame")->required();
  render->add_option("--fps", render_fps, "frames per second (default: the stored scenario's)")
      ->check(real_in(0, 120, true, "> 0 and <= 120"));
  render->add_option("--frame", still, "render the frame nearest this simulated time (min) to a PNG still")
      ->check(real_in(0, HUGE_VAL, false, "a finite number >= 0 (min)"));

  auto* keys = app.add_subcommand("keys", "every scenario key: unit, default, allowed range, thesis section, owner (Markdown)");

  auto* cal = app.add_subcommand("calibrate-bending", "bending stiffness B (J*m) of k^a by the cantilever of thesis 2.2");
  cal->add_option("--ka", ka, "angular spring stiffness k^a (N*m)")->required()->check(CLI::PositiveNumber);
  cal->add_option("--particles", particles, "particles per cell N")->capture_default_str()->check(CLI::Range(3, 100));
  cal->add_option("--length", length, "cell length L (um)")->capture_default_str()->check(CLI::PositiveNumber);
  cal->add_option("--width", width, "cell width W (um)")->capture_default_str()->check(CLI::PositiveNumber);
  cal->add_option("--k-linear", k_linear, "linear spring stiffness (N/m)")->capture_default_str()->check(CLI::PositiveNumber);

  std::string an_in, an_out = "analysis", an_orient = "pole";
  double an_skip = 0;
  bool an_no_plots = false;
  auto* analyze = app.add_subcommand("analyze", "alignment, speed, clusters and autocorrelation of a trajectory: CSV, JSON, PNG");
  analyze->add_option("trajectory", an_in, "H5MD trajectory written by myxo")->required()->check(CLI::ExistingFile);
  analyze->add_option("--out", an_out, "output directory")->capture_default_str();
  analyze->add_option("--skip", an_skip, "skip the first minutes (the thesis skips 60 in Chapters 4-5)")->capture_default_str();
  analyze->add_option("--orientation", an_orient, "pole (pole to pole, Ch 2) | leading (leading segment, Ch 4)")->capture_default_str();
  analyze->add_flag("--no-plots", an_no_plots, "CSV and JSON only, no gnuplot PNGs");

  myxo::cli::SweepArgs sw;
  auto* sweep = app.add_subcommand("sweep", "run a parameter sweep (axes x seeds) on all cores into one table; resumes; exit 1 if a run failed");
  sweep->add_option("spec", sw.spec, "sweep spec TOML (docs/SWEEP.md) or shipped sweep name (see `myxo list`)")->required();
  sweep->add_option("--out", sw.out, "output directory")->capture_default_str();
  auto* sw_slurm = sweep->add_flag("--slurm", sw.slurm, "run nothing: write OUT/sweep.sbatch, a Slurm job array of one task per run, and print how to submit it");
  sweep->add_option("--partition", sw.partition, "with --slurm: the Slurm partition (default: the cluster's)")->needs(sw_slurm);
  sweep->add_option("--time", sw.time, "with --slurm: time limit per task, Slurm's D-H:M:S forms (default: from the run's size, docs/MODEL.md D61)")->needs(sw_slurm);
  sweep->add_flag("--submit", sw.submit, "with --slurm: submit the script with sbatch and print the job id")->needs(sw_slurm);
  auto* sw_collect = sweep->add_flag("--collect", sw.collect, "run nothing: gather the finished runs in OUT into table.csv and the plot; exit 1 naming the unfinished ones")->excludes(sw_slurm);
  sweep->add_option("--task", sw.task, "run only run I of the sweep (0-based, table order), as a Slurm array task does")
      ->check(CLI::Range(0, 100000000))->excludes(sw_slurm)->excludes(sw_collect);

  myxo::cli::ScenarioArgs prec_args;
  myxo::cli::PrecisionArgs prec;
  std::string prec_out = "precision";
  bool prec_no_plot = false;
  auto* precision = app.add_subcommand(
      "precision", "work-precision of the integrators on a scenario: error vs wall time against a tight reference");
  prec_args.scenario.clear();
  precision->add_option("scenario", prec_args.scenario, "scenario file or shipped name (e.g. precision/collision)");
  precision->add_option("--set", prec_args.sets, "override a scenario value, section.key=value in the file's units (repeatable)");
  precision->add_option("--out", prec_out, "output directory (precision.csv, precision_runs.csv, precision.png)")
      ->capture_default_str();
  precision->add_option("--integrators", prec.integrators, "integrators to compare, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  precision->add_option("--atols", prec.atols, "absolute tolerances (m), comma-separated")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  precision->add_option("--reference-integrator", prec.reference_integrator, "integrator of the reference runs")
      ->capture_default_str();
  precision->add_option("--reference-atol", prec.reference_atol, "tolerance of the reference runs (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  precision->add_option("--horizon", prec.horizon, "time of the pointwise position error (s), <= output.duration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  precision->add_option("--seeds", prec.seeds, "seeds for the ensemble observables (scenario seed, seed+1, ...)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  prec_args.threads = 1;
  precision->add_option("--threads", prec_args.threads, "OpenMP threads per run (runs are sequential; 0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  precision->add_flag("--no-plot", prec_no_plot, "CSV and table only, no gnuplot PNG");
  precision->add_option("--replot", prec.replot,
                        "run nothing: draw DIR/precision.png again from DIR/precision.csv and precision.json")
      ->check(CLI::ExistingDirectory);

  auto* list = app.add_subcommand("list", "list the shipped scenarios with their descriptions");

  if (const int rc = myxo::cli::produce_commands(app, argc, argv); rc >= 0) return rc;  // produce, gallery
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // one line: "myxo: --fps: ... (see --help)"
    std::fprintf(stderr, "myxo: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    if (*run) return myxo::cli::cmd_run(run_args, run_out, resume, overwrite, no_velocity);
    if (*movie) return myxo::cli::cmd_movie(movie_args, movie_render, movie_out, movie_traj);
    if (*render) return myxo::cli::cmd_render(render_in, render_render, render_out, render_fps, still);
    if (*cal) return myxo::cli::cmd_calibrate(ka, particles, length, width, k_linear);
    if (*analyze) return myxo::cli::cmd_analyze(an_in, an_out, an_skip, an_orient, !an_no_plots);
    if (*sweep) return myxo::cli::cmd_sweep(sw);
    if (*precision) {
      prec.plot = !prec_no_plot;
      return myxo::cli::cmd_precision(prec_args, prec, prec_out);
    }
    if (*list) return myxo::cli::cmd_list();
    if (*keys) {
      std::fputs(myxo::scenario_keys_markdown().c_str(), stdout);
      return 0;
    }
  } catch (const myxo::ScenarioError& e) {
    std::fprintf(stderr, "myxo: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "myxo: %s\n", e.what());
    return 2;
  } catch (const myxo::InputError& e) {  // e.g. a malformed trajectory (docs/FORMAT.md "Reader limits")
    std::fprintf(stderr, "myxo: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "myxo: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
