#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <omp.h>

#include "myxo/analyze.hpp"
#include "myxo/calibration.hpp"
#include "myxo/h5md.hpp"
#include "myxo/output.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/precision.hpp"
#include "myxo/produce.hpp"
#include "myxo/render.hpp"
#include "myxo/run_lock.hpp"
#include "myxo/sweep.hpp"
#include "myxo/units.hpp"
#include "progress.hpp"

namespace fs = std::filesystem;

namespace myxo::cli {

namespace {

// A shipped scenario in a subfolder ("precision/collision") by name, else load_scenario's rules.
std::string scenario_path(const std::string& name) {
  std::error_code ec;
  if (!fs::exists(name, ec) && name.find('/') != std::string::npos) {
    const fs::path p = fs::path(scenarios_dir()) / (name + ".toml");
    if (fs::exists(p, ec)) return p.string();
  }
  return name;
}

Scenario load(const ScenarioArgs& a) {
  Scenario s = load_scenario(scenario_path(a.scenario));
  if (!a.sets.empty()) apply_overrides(s, a.sets);
  if (a.threads >= 0) s.threads = a.threads;
  return s;
}

render::RenderOptions render_options(const Scenario& s, const RenderArgs& r) {
  render::RenderOptions o;
  o.width = s.output.width;
  o.height = s.output.height;
  o.colouring = render::parse_colouring(r.colouring.empty() ? s.output.colouring : r.colouring);
  o.view = render::parse_view(r.view.empty() ? s.output.view : r.view);
  o.camera_x_m = s.output.camera_x;
  o.camera_y_m = s.output.camera_y;
  o.camera_extent_m = s.output.camera_extent;
  o.camera_elevation_rad = s.output.camera_elevation;
  o.speed_max_um_min = units::to_um_per_min(s.output.speed_max > 0 ? s.output.speed_max : 2 * s.model.cell.v_b);
  o.samples = r.samples;
  o.title = s.output.title;
  o.furniture = !r.no_furniture;
  if (!s.model.domain.periodic) o.extent_m = s.model.domain.side;
  return o;
}

// What the simulation must put in each frame for a colouring: nothing else is computed.
FrameNeeds frame_needs(render::Colouring c) {
  const render::Needs n = render::needs(c);
  FrameNeeds f;
  f.velocity = n.velocity;
  f.segment_energy = n.segment_energy;
  f.cluster = n.cluster;
  return f;
}

void ensure_parent(const std::string& path) {
  const fs::path p = fs::path(path).parent_path();
  if (!p.empty()) fs::create_directories(p);
}

void print_stats(const Scenario& s, const RunResult& r) {
  const double sim_min = units::to_min(r.simulated - r.started);  // this invocation's, like the wall time
  std::printf("%s: %.2f simulated min in %.1f s wall (%.2f s per simulated min); %ld accepted, %ld rejected steps, "
              "%ld rhs evaluations, %ld reversals, %d frames\n",
              s.name.c_str(), sim_min, r.stats.wall_seconds, sim_min > 0 ? r.stats.wall_seconds / sim_min : 0.0,
              r.stats.accepted, r.stats.rejected, r.stats.rhs_evaluations, r.stats.reversals, r.frames);
}

// Runs a scenario with a progress bar and clean stop on SIGINT/SIGTERM (RunResult::interrupted,
// the summary says "interrupted").
RunResult run_with_progress(const Scenario& s, RunOptions opt) {
  install_interrupt_handler();
  Progress bar(s.output.duration, s.name);
  auto user = opt.on_frame;
  opt.on_frame = [&](const Frame& f, const Simulation& sim) {
    if (user) user(f, sim);
    bar.update(f.time);
  };
  opt.stop = [] { return interrupted(); };
  RunResult r;
  try {
    r = run_scenario(s, opt);
  } catch (...) {
    bar.finish();  // end the bar's line: the error message gets a line of its own
    throw;
  }
  bar.finish();
  return r;
}

}  // namespace

int cmd_run(const ScenarioArgs& a, const std::string& out_dir, bool resume, bool overwrite, bool no_velocity) {
  if (resume && overwrite) throw std::invalid_argument("run: --resume and --overwrite exclude each other");
  const Scenario s = load(a);
  const RunLock lock(out_dir);  // before anything is written in the folder; held until we return
  const std::string status = run_status(out_dir);
  if (!resume && !overwrite && (status == "complete" || status == "failed"))
    throw std::invalid_argument(out_dir + ": holds a finished run (summary.json: " + status +
                                "); use --overwrite to run again there, --resume to continue it, or another --out");
  RunOptions opt;
  opt.trajectory = (fs::path(out_dir) / "trajectory.h5").string();
  opt.summary = (fs::path(out_dir) / "summary.json").string();
  opt.scenario_copy = (fs::path(out_dir) / "scenario.toml").string();  // written once a resume is accepted
  opt.resume = resume;
  opt.needs = frame_needs(render::parse_colouring(s.output.colouring));  // what the scenario's movie will need
  opt.needs.velocity = !no_velocity;
  try {
    const RunResult r = run_with_progress(s, opt);
    if (r.interrupted) {
      std::fprintf(stderr, "\nmyxo: interrupted; %s holds every finished frame; continue with --resume\n",
                   opt.trajectory.c_str());
      return interrupt_exit_code();
    }
    print_stats(s, r);
    std::printf("wrote %s and %s\n", opt.trajectory.c_str(), opt.summary.c_str());
  } catch (const IntegrationError& e) {
    std::fprintf(stderr, "myxo: error: %s (%s holds every finished frame; %s says \"failed\")\n", e.what(),
                 opt.trajectory.c_str(), opt.summary.c_str());
    return 1;
  }
  return 0;
}

int cmd_movie(const ScenarioArgs& a, const RenderArgs& ra, const std::string& out_arg, const std::string& trajectory) {
  const Scenario s = load(a);
  const std::string out = out_arg.empty() ? s.name + ".mp4" : out_arg;
  const render::RenderOptions ro = render_options(s, ra);
  // The trajectory's folder is locked like a run's: no second writer of a file in it.
  std::unique_ptr<RunLock> lock;
  if (!trajectory.empty()) {
    const fs::path parent = fs::path(trajectory).parent_path();
    lock = std::make_unique<RunLock>(parent.empty() ? std::string(".") : parent.string());
  }
  ensure_parent(out);
  render::Renderer renderer(ro);
  render::VideoWriter video(out, s.output.fps, cv::Size(ro.width, ro.height));
  RunOptions opt;
  opt.trajectory = trajectory;
  opt.needs = frame_needs(ro.colouring);
  opt.on_frame = [&](const Frame& f, const Simulation&) { video.write(renderer.draw(f)); };
  int code = 0;
  const RunResult r = run_with_progress(s, opt);
  video.close();  // checked: the movie reads back with every frame, else it is removed and this throws
  if (r.interrupted) {
    std::fprintf(stderr, "\nmyxo: interrupted; %s holds the %d frames made so far\n", out.c_str(), video.frames());
    code = interrupt_exit_code();
  } else {
    print_stats(s, r);
  }
  std::printf("wrote %s (%d frames, %.1f s at %.0f fps)\n", out.c_str(), video.frames(), video.frames() / s.output.fps,
              s.output.fps);
  return code;
}

int cmd_render(const std::string& trajectory, const RenderArgs& ra, const std::string& out, double fps,
               double still_time_min) {
  const TrajectoryReader reader(trajectory);
  Scenario s;  // output settings from the scenario stored in the file, when it parses
  try {
    s = parse_scenario(reader.meta().scenario_text, trajectory + ":/parameters/scenario");
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "myxo: note: stored scenario not usable (%s); using default output settings\n", e.what());
  }
  const render::RenderOptions ro = render_options(s, ra);
  render::Renderer renderer(ro);
  ensure_parent(out);
  const render::Needs need = render::needs(ro.colouring);
  std::vector<std::vector<int32_t>> clusters;  // tracked over the whole file, only if the colouring uses them
  if (need.cluster) clusters = analysis::tracked_cluster_ids(trajectory);
  auto frame_at = [&](int i) {
    Frame f = reader.read(i);
    if (need.cluster) f.cluster = clusters.at(static_cast<size_t>(i));
    if (need.velocity && f.velocity.empty())
      throw std::runtime_error(trajectory + ": has no velocities for speed colouring; run without --no-velocity");
    if (need.segment_energy && f.segment_energy.empty())
      throw std::runtime_error(trajectory + ": has no strain energies; run it with output.colouring = \"strain\"");
    return f;
  };
  if (still_time_min >= 0) {  // one still image
    const std::vector<double> times = reader.times();
    if (times.empty()) throw std::runtime_error(trajectory + ": no frames");
    const double t = still_time_min * units::minute;
    const auto best = std::min_element(times.begin(), times.end(),
                                       [t](double x, double y) { return std::abs(x - t) < std::abs(y - t); });
    const int index = static_cast<int>(best - times.begin());
    render::write_png(out, renderer.draw(frame_at(index)));
    std::printf("wrote %s (frame %d at %.2f min)\n", out.c_str(), index, units::to_min(times[index]));
    return 0;
  }
  install_interrupt_handler();
  render::VideoWriter video(out, fps > 0 ? fps : s.output.fps, cv::Size(ro.width, ro.height));
  const int n = reader.frames();
  Progress bar(n, "render");
  for (int i = 0; i < n && !interrupted(); ++i) {
    video.write(renderer.draw(frame_at(i)));
    bar.update(i + 1);
  }
  bar.finish();
  video.close();
  std::printf("wrote %s (%d frames)\n", out.c_str(), video.frames());
  return interrupted() ? interrupt_exit_code() : 0;
}

int cmd_calibrate(double k_a, int particles, double length_um, double width_um, double k_linear) {
  CellParams cell;
  cell.N = particles;
  cell.L = length_um * units::um;
  cell.W = width_um * units::um;
  cell.k_l = k_linear;
  const CantileverResult r = calibrate_bending(cell, k_a);
  std::printf("k^a = %.4g N*m  ->  B = %.4g J*m   (tip force %.4g pN, deflection %.4g um; cantilever of thesis 2.2, "
              "particles 0-1 clamped)\n",
              k_a, r.B, units::to_pN(r.force), units::to_um(r.deflection));
  return 0;
}

int cmd_analyze(const std::string& trajectory, const std::string& out_dir, double skip_min,
                const std::string& orientation, bool plots) {
  analysis::AnalyzeOptions o;
  if (orientation == "pole")
    o.orientation = analysis::Orientation::PoleToPole;
  else if (orientation == "leading")
    o.orientation = analysis::Orientation::LeadingSegment;
  else
    throw std::invalid_argument("--orientation: '" + orientation + "' is not allowed; allowed: pole, leading");
  o.skip_s = skip_min * units::minute;
  o.out_dir = out_dir;
  o.plots = plots;
  fs::create_directories(out_dir);
  const TrajectoryReader reader(trajectory);
  try {  // gliding speed for the normalisation, from the stored scenario
    o.v_b = parse_scenario(reader.meta().scenario_text, trajectory).model.cell.v_b;
  } catch (const ScenarioError&) {
  }
  const analysis::AnalyzeSummary a = analysis::analyze_trajectory(trajectory, o);
  std::printf("%s: %d of %d frames analysed (from %.1f min): mean alignment C = %.3f, mean speed / v_b = %.3f, "
              "mean max cluster size = %.1f\n",
              trajectory.c_str(), a.frames_analysed, a.frames_total, units::to_min(a.t_first_s), a.mean_alignment,
              a.mean_speed_over_vb, a.mean_max_cluster_size);
  if (a.rotation_frames > 0)
    std::printf("rotating aggregates (D77): %d at the last frame holding %.3f of the cells; mean fraction %.3f\n",
                a.final_rotating_aggregates, a.final_rotating_fraction, a.mean_rotating_fraction);
  const FlailingPaths fp = flailing_paths(trajectory, o.skip_s);  // thesis Fig 2.A.1
  if (fp.intervals > 0) {
    std::printf("flailing (thesis 2.A.1): leading particle s_l = %.4g um, trailing s_t = %.4g um, s_t/s_l = %.4f "
                "over %.4g-%.4g min (mean over cells)\n",
                units::to_um(fp.s_lead_m), units::to_um(fp.s_trail_m), fp.ratio, units::to_min(fp.t_first_s),
                units::to_min(fp.t_last_s));
    write_flailing_json(fp, (fs::path(out_dir) / "flailing.json").string());
  }
  if (a.autocorrelation_done)
    std::printf("orientation autocorrelation decay time: %s\n",
                a.decay.reached ? (std::to_string(units::to_min(a.decay.time)) + " min").c_str() : "not reached");
  std::printf("wrote %s/timeseries.csv, analysis.json%s%s\n", out_dir.c_str(), fp.intervals > 0 ? ", flailing.json" : "",
              plots ? " and PNG plots" : "");
  return 0;
}

int cmd_precision(const ScenarioArgs& a, const PrecisionArgs& p, const std::string& out_dir) {
  if (!p.replot.empty()) {  // plot again from a finished run's precision.csv and precision.json
    const PrecisionReport rep = read_precision(p.replot);
    const std::string png = (fs::path(p.replot) / "precision.png").string();
    std::printf("%s", precision_table(rep).c_str());
    plot_precision(rep, png);
    std::printf("wrote %s\n", png.c_str());
    return 0;
  }
  if (a.scenario.empty()) throw std::invalid_argument("precision: give a scenario (or --replot DIR)");
  const Scenario s = load(a);
  PrecisionOptions o = p;
  o.threads = a.threads < 0 ? 1 : a.threads;
  if (o.threads == 0) o.threads = omp_get_max_threads();
  validate_precision_options(s, o);
  if (p.plot && !output::gnuplot_available())
    throw std::invalid_argument("precision: gnuplot not found on PATH (Debian: gnuplot-nox); use --no-plot");
  fs::create_directories(out_dir);
  output::write_file_atomic((fs::path(out_dir) / "scenario.toml").string(), s.resolved_toml);
  install_interrupt_handler();
  if (!scenario_uses_seed(s) && p.seeds > 1)
    std::fprintf(stderr, "myxo precision: note: %s does not depend on the seed (no reversals, %s start): one seed\n",
                 s.name.c_str(), "deterministic");
  if (s.model.parallel_contacts == ParallelContacts::Interval)
    std::fprintf(stderr, "myxo precision: note: contacts.parallel = \"interval\" is not the gradient of the contact "
                         "energy within 10 degrees of parallel: the power-balance residual (c) is not zero there even "
                         "for exact integration; (a) and (b) are unaffected\n");
  PrecisionReport rep;
  try {
    rep = run_precision(s, o, [&](const PrecisionRun& r, int done, int total) {
      std::fprintf(stderr, "[%d/%d] %s%s atol %.1e seed %llu: %s (%.2f s wall)\n", done, total,
                   r.reference ? "reference " : "", r.integrator.c_str(), r.atol,
                   static_cast<unsigned long long>(r.seed), r.failed ? ("FAILED: " + r.error).c_str() : "ok",
                   r.wall_s);
      if (interrupted()) throw Interrupted();
    });
  } catch (const Interrupted&) {
    std::fprintf(stderr, "myxo precision: interrupted; nothing written\n");
    return interrupt_exit_code();
  }
  const std::string csv = (fs::path(out_dir) / "precision.csv").string();
  write_precision_csv(rep, csv);
  write_precision_runs_csv(rep, (fs::path(out_dir) / "precision_runs.csv").string());
  write_precision_meta(rep, (fs::path(out_dir) / "precision.json").string());
  std::printf("%s", precision_table(rep).c_str());
  std::string png;
  if (p.plot) {
    png = (fs::path(out_dir) / "precision.png").string();
    plot_precision(rep, png);
  }
  std::printf("wrote %s, %s/precision_runs.csv, precision.json%s%s\n", csv.c_str(), out_dir.c_str(),
              png.empty() ? "" : " and ", png.c_str());
  return 0;
}

int cmd_list() {
  auto scenes = [](const fs::path& dir, const std::string& prefix) {
    std::vector<fs::path> files;
    std::error_code ec;
    if (fs::is_directory(dir, ec))
      for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".toml") files.push_back(e.path());
    // Natural order: movie-2.9 before movie-2.10.
    auto key = [](const fs::path& p) { return natural_key(p.stem().string()); };
    std::sort(files.begin(), files.end(), [&](const fs::path& x, const fs::path& y) { return key(x) < key(y); });
    for (const auto& f : files) {
      const std::string name = prefix + f.stem().string();
      try {
        const Scenario s = load_scenario(f.string());
        std::printf("%-14s %s\n", name.c_str(), s.description.c_str());
      } catch (const std::exception& e) {
        std::printf("%-14s (invalid: %s)\n", name.c_str(), e.what());
      }
    }
  };
  scenes(scenarios_dir(), "");
  std::printf("\nprecision scenes (myxo precision precision/NAME):\n");
  scenes(fs::path(scenarios_dir()) / "precision", "precision/");
  std::printf("\nsweeps (myxo sweep NAME):\n");
  for (const auto& [name, desc] : shipped_sweeps()) std::printf("%-14s %s\n", name.c_str(), desc.c_str());
  return 0;
}

}  // namespace myxo::cli
