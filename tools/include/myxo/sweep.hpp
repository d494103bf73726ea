#pragma once
// Parameter sweeps: a TOML spec names a base scenario, parameter lists (axes) and seeds; the
// cartesian product is run on local cores (one thread per run, scenario.threads = 1), every run
// is analysed, and the measures are collected into one table. Finished runs are skipped on a
// second call (resume). docs/SWEEP.md describes the spec, the outputs and the resume rules.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace myxo {

struct SweepSpec {           // parsed from a TOML spec file
  std::string scenario;      // base scenario path or shipped name
  // key -> values (as TOML value text: 1.2e-23, "rear", true; bare words are accepted for
  // string keys), cartesian product with the first axis varying slowest.
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  std::vector<uint64_t> seeds;     // innermost; empty: the base scenario's seed (after sets)
  std::vector<std::string> sets;   // fixed "section.key=value" overrides applied to every run
  double skip_min = 0;             // analysis skip (analysis::AnalyzeOptions::skip_s), min
  std::string orientation = "pole";  // pole | leading (analysis orientation)
  int parallel = 0;                // concurrent runs (0 = cores)
  std::string plot = "final_alignment";  // the plotted measure: final_alignment | flailing_ratio
};

// Reads and checks a spec file: schema (unknown keys, types, empty or duplicate lists), then the
// base scenario, the sets, and every axis value on top of the sets, so a bad key fails here and
// not hours into the sweep. `scenario` is resolved relative to the spec file's directory when
// such a file exists (else it is passed to load_scenario as is: a path or a shipped name).
// Throws ScenarioError, one line naming the spec file and the key; scenario errors keep their
// text ("spec.toml: axes: cell.sped: unknown key (did you mean cell.speed?); allowed: ...").
SweepSpec load_sweep(const std::string& path);

// The checks of load_sweep on an already built spec (run_sweep calls it). `origin` is the
// name used in messages.
void check_sweep(const SweepSpec& spec, const std::string& origin = "<sweep>");

struct SweepRow {
  std::map<std::string, std::string> params;  // axis key -> value (display text, strings unquoted)
  uint64_t seed = 0;
  std::string dir;       // run directory (out_dir/<run name>), "" from expand_sweep without out_dir
  bool skipped = false;  // true: already done (complete and analysed, or failed); row re-read from disk
  // measures (NaN when unavailable, e.g. failed runs)
  double final_alignment = 0;        // alignment C of the last frame (analysis::alignment)
  double mean_alignment = 0;         // mean C over the analysed frames
  double mean_speed_over_vb = 0;     // mean cell speed / v_b over the analysed frames
  double mean_max_cluster_size = 0;  // cells
  double s_lead = 0, s_trail = 0;    // flailing_paths over the analysed frames, m
  double flailing_ratio = 0;         // s_trail / s_lead (thesis Fig 2.A.1)
  double wall_s = 0;                 // simulation wall time of the last invocation (summary.json)
  std::string status;                // "complete", "pending" or "failed: <message>"
};

// Deterministic directory name of a run: "<key>=<value>_..._seed=<n>", axis order, characters
// outside [A-Za-z0-9._+-] replaced by '-' (and then an 8-hex-digit hash of the exact text added).
std::string sweep_run_name(const std::vector<std::pair<std::string, std::string>>& params, uint64_t seed);

// The runs of a spec in table order (first axis slowest, seeds innermost), status "pending".
// Loads the base scenario only when spec.seeds is empty. Throws ScenarioError for empty axes.
std::vector<SweepRow> expand_sweep(const SweepSpec& spec, const std::string& out_dir = "");

// Runs every row of expand_sweep(spec, out_dir) that is not finished, `parallel` at a time, and
// writes out_dir/<run>/{scenario.toml, trajectory.h5, summary.json, analysis/...},
// out_dir/table.csv (rewritten after every run; spec order) and, when the first axis is numeric,
// out_dir/<first axis>.png (final alignment vs the first axis, one line per combination of the
// other axes, mean over seeds with min/max error bars; skipped with a note on stderr if gnuplot
// is missing). An exception in one run marks its row "failed: <message>" and the others go on.
// A run whose summary.json says "failed" (run_scenario stopped it as unstable) counts as finished
// with that failure: later calls report it (skipped, "failed: <summary error>") and do not run it
// again; delete its directory to run it again.
// on_done is called once per row as it finishes, serialised (never two at once), from a worker
// thread. Returns the rows in spec order. Throws ScenarioError if check_sweep fails.
std::vector<SweepRow> run_sweep(const SweepSpec& spec, const std::string& out_dir,
                                std::function<void(const SweepRow&)> on_done = {});

// A spec path as given, if that file exists, else a shipped sweep: scenarios_dir()/sweeps/NAME or
// NAME.toml. Throws std::invalid_argument naming the shipped sweeps.
std::string sweep_spec_path(const std::string& spec);

// The shipped sweeps (scenarios_dir()/sweeps/*.toml), natural order: name -> the file's first
// comment line.
std::vector<std::pair<std::string, std::string>> shipped_sweeps();

// The flailing measure of thesis Fig 2.A.1: s_l and s_t, the path lengths of the leading and the
// trailing particle, summed over the stored frames from skip_s on (|r(t_k+1) - r(t_k)|, minimum
// image in a periodic box; the leading end by each interval's starting engine direction), mean
// over cells; ratio = s_t / s_l (the thesis: a cell flails when s_t / s_l > 1.05 over 1000 s).
// The frames are the sampling: the thesis figure needs frames of about 1 s. NaN without an interval.
struct FlailingPaths {
  double s_lead_m = std::numeric_limits<double>::quiet_NaN();
  double s_trail_m = std::numeric_limits<double>::quiet_NaN();
  double ratio = std::numeric_limits<double>::quiet_NaN();
  double t_first_s = 0, t_last_s = 0;  // the span measured
  int intervals = 0;
};
FlailingPaths flailing_paths(const std::string& trajectory, double skip_s = 0);
// {"s_lead_um", "s_trail_um", "s_trail_over_s_lead", "from_s", "to_s", "intervals"}, atomically.
void write_flailing_json(const FlailingPaths& p, const std::string& path);

// Header line of table.csv (units in brackets; axis columns in the scenario's user units).
std::string sweep_table_header(const SweepSpec& spec);

}  // namespace myxo
