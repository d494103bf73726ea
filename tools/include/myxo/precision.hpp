#pragma once
// Work-precision of the integrators on a scenario (`myxo precision`, docs/NUMERICS.md): every
// (integrator, atol) runs the scene for each seed, and is compared with a reference run
// (by default dopri5 at atol 2.5e-13) in three ways:
//  (a) particle positions at a short horizon against the reference with the same seed: max and
//      RMS over particles (um, minimum image in a periodic box);
//  (b) population observables over the whole run: the time means (over the scenario's frames,
//      t = 0 included) of the mean speed / v_b, of the global alignment C and of the clustered
//      fraction (cells in clusters of >= 2, thesis 4.2's definition; sim/analysis),
//      as ensemble means over the seeds with a 95% Student-t interval of the mean; the error is
//      |mean - reference mean|, flagged when it is at most the reference's interval;
//  (c) the overdamped power balance residual |R| / integral P_dissipated (myxo/power_balance.hpp),
//      which needs no reference.
// Runs are sequential (one at a time, `threads` OpenMP threads each) so that wall times do not
// compete with each other; the power-balance hook's time is not counted.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "myxo/power_balance.hpp"
#include "myxo/scenario.hpp"

namespace myxo {

struct PrecisionOptions {
  std::vector<std::string> integrators{"dopri5", "rosenbrock"};
  std::vector<double> atols{2.5e-9, 2.5e-10, 2.5e-11, 2.5e-12};  // m
  std::string reference_integrator = "dopri5";
  double reference_atol = 2.5e-13;  // m
  double horizon = 10;              // s, for the position error (a); <= output.duration
  int seeds = 3;                    // scenario seed, seed + 1, ...
  int threads = 1;                  // OpenMP threads per run
};

// One run: (integrator, atol, seed).
struct PrecisionRun {
  std::string integrator;
  double atol = 0;
  uint64_t seed = 0;
  bool reference = false;
  bool failed = false;
  std::string error;  // why it failed
  double wall_s = 0, cpu_s = 0;  // in the integration (advance_to), without the power-balance hook
  long accepted = 0, rejected = 0, rhs = 0, reversals = 0, w4_retries = 0;
  // (a) against the reference with the same seed (NaN for the reference itself)
  double pos_err_max_um = 0, pos_err_rms_um = 0, pos_err_max_norev_um = 0;
  double pos_err_sumsq_um2 = 0;  // sum over particles of the squared error
  int particles = 0;
  // (b) time means over the frames
  double speed_over_vb = 0, alignment = 0, clustered = 0;
  int frames = 0;
  // (c)
  PowerBalanceResult power;
};

// Mean over seeds and the half-width of its 95% Student-t interval (0 with one seed of a
// deterministic scene, NaN with one seed of a random one).
struct EnsembleStat {
  double mean = 0, ci95 = 0;
  int n = 0;
};

// One (integrator, atol), aggregated over its seeds; or the reference.
struct PrecisionRow {
  bool reference = false;
  std::string integrator;
  double atol = 0;
  int seeds = 0, failed = 0;
  std::string error;  // first failure
  double wall_s = 0, cpu_s = 0, accepted = 0, rejected = 0, rhs = 0, w4_retries = 0;  // means per seed
  double pos_err_max_um = 0;        // max over particles and seeds
  double pos_err_rms_um = 0;        // RMS over particles of all seeds
  double pos_err_max_norev_um = 0;  // max over cells that reversed before the horizon in neither run
  EnsembleStat speed, alignment, clustered;
  double speed_err = 0, alignment_err = 0, clustered_err = 0;  // |mean - reference mean|
  int speed_below = -1, alignment_below = -1, clustered_below = -1;  // error <= reference ci95: 1 / 0, -1 undefined
  double power_rel = 0;       // mean over seeds of |R| / integral P_diss
  double power_rel_max = 0;   // max over seeds
  double power_quad_rel = 0;  // max over seeds of |R(cubic) - R(trapezoid)| / integral P_diss
};

struct PrecisionReport {
  std::string scenario;
  int cells = 0;
  double duration = 0, frame_interval = 0, horizon = 0;  // s
  bool deterministic = false;  // the seed does not enter the scene: one seed was run
  std::vector<uint64_t> seeds;
  std::vector<PrecisionRun> runs;  // every run, references first for each seed
  std::vector<PrecisionRow> rows;  // reference first, then integrators x atols
  const PrecisionRow& reference() const { return rows.front(); }
};

// Whether the scenario's outcome depends on its seed (random initial configurations, reversals).
bool scenario_uses_seed(const Scenario& s);

// Throws std::invalid_argument for bad options (unknown integrator, atol <= 0, horizon outside
// (0, duration], seeds < 1, threads < 1).
void validate_precision_options(const Scenario& s, const PrecisionOptions& o);

// Runs everything (validate_precision_options first). on_run (optional) is called after each
// run, and may throw to stop. Throws std::runtime_error when a reference run fails.
PrecisionReport run_precision(const Scenario& s, const PrecisionOptions& o,
                              const std::function<void(const PrecisionRun&, int done, int total)>& on_run = {});

// precision.csv: one row per (integrator, atol) and the reference; units in the header names.
void write_precision_csv(const PrecisionReport& r, const std::string& path);
// precision_runs.csv: one row per run (every seed).
void write_precision_runs_csv(const PrecisionReport& r, const std::string& path);
// precision.json: the report's metadata (scenario, cells, times, seeds, reference), for a replot.
void write_precision_meta(const PrecisionReport& r, const std::string& path);
// Reads dir/precision.csv and dir/precision.json back: the rows and metadata (no per-run data),
// enough to plot again. Throws std::runtime_error naming the file on a missing or bad file.
PrecisionReport read_precision(const std::string& dir);
// The work-precision plot (2x2 panels, log-log error vs wall time, one curve per integrator) via
// gnuplot; its data in png_path + ".dat". Throws std::runtime_error if gnuplot is missing or fails.
void plot_precision(const PrecisionReport& r, const std::string& png_path);
// A short fixed-width table for a terminal.
std::string precision_table(const PrecisionReport& r);

}  // namespace myxo
