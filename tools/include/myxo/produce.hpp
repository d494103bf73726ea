#pragma once
// `myxo produce`: every chosen shipped scenario simulated (resumed, or skipped when complete),
// rendered to an H.264 movie and a poster still, and analysed, into one folder per movie
// (OUT/<name>/), plus one table of the lot (OUT/produce.csv, OUT/produce.md, OUT/produce.json).
// Each step is a child process of the myxo executable (`run`, `render`, `analyze`), so a crash or
// an unstable run stops that movie only. docs/GALLERY.md describes the folders and the columns.
#include <functional>
#include <string>
#include <vector>

namespace myxo {

struct ProduceOptions {
  std::vector<std::string> patterns;  // shipped names or globs ("movie-2.*"); empty: every movie-*
  std::string out_dir;
  int jobs = 1;                       // scenarios at once; each gets max(1, threads / jobs) threads
  int threads = 0;                    // threads in all (0: all cores)
  std::vector<std::string> sets;      // "section.key=value" for every scenario
  double duration_min = 0;            // > 0: output.duration of every scenario (min)
  double calibrate_s = 10;            // wall-time cap of each calibration run (s); 0: size model only
  std::string myxo_exe;               // the myxo executable the steps run as
  double report_every_s = 30;         // progress lines of running movies this often
  std::function<bool()> stop;         // asked between movies and every report: true starts no more
};

// One row of the table (a movie). Times in s unless named _min; sizes in bytes (0: no file).
struct ProduceRow {
  std::string name;                 // scenario name, e.g. "movie-2.6"
  int chapter = 0;                  // from the name (movie-<chapter>.<n>); 0 for others (demo)
  std::string status = "pending";   // complete | skipped (complete before) | failed: <why> | pending
  double duration_min = 0;          // asked for (output.duration)
  double simulated_min = 0;         // reached (summary.json)
  double wall_s = 0;                // this produce call's wall time for the movie (all steps)
  double sim_wall_s = 0;            // summary.json timing.wall_s (the last run invocation)
  double estimate_s = 0;            // the estimate printed before the start
  std::string estimate_from;        // calibration | previous run | size model
  long steps = 0, rejected = 0;     // accepted and rejected steps (summary.json)
  int cells = 0, particles = 0;
  std::string integrator;
  double atol_m = 0;
  long trajectory_bytes = 0, movie_bytes = 0, poster_bytes = 0;
};

// Shipped scenario names (stems of scenarios_dir()/*.toml) matching any pattern (fnmatch),
// in natural order (movie-2.9 before movie-2.10). Empty patterns: every "movie-*". Throws
// std::invalid_argument naming a pattern that matches nothing.
std::vector<std::string> select_scenarios(const std::vector<std::string>& patterns);

// Natural-order key of a name ("movie-2.10" sorts after "movie-2.9").
std::string natural_key(const std::string& name);

// Size model: wall seconds per simulated minute of a scenario of `cells` x `particles`
// (kSizeModelRate s per particle per simulated minute on one thread, linear in particles).
double size_model_rate(int cells, int particles, int threads);
constexpr double kSizeModelRate = 0.012;  // measured: demo, 20 cells x 10 particles, 1 thread
// Rough cost of rendering and analysing `frames` frames of `cells` cells (s).
double post_cost(int frames, int cells);

// Plans the rows (status pending) with their estimates: a previous run's measured rate in its
// folder, else a calibration run of calibrate_s wall seconds at most, else the size model.
// Throws ScenarioError for a bad --set or scenario.
std::vector<ProduceRow> plan_produce(const ProduceOptions& o, std::function<void(const std::string&)> note = {});

// Runs the planned rows, `jobs` at once; `line` gets every progress line (serialised). The table
// files are rewritten after every movie. Returns the rows (status filled in).
std::vector<ProduceRow> run_produce(const ProduceOptions& o, std::vector<ProduceRow> rows,
                                    std::function<void(const std::string&)> line);

// The table: rows of OUT/produce.json merged with `rows` (a movie's new row replaces its old one),
// written to OUT/produce.{json,csv,md}, natural order.
std::vector<ProduceRow> merge_produce_table(const std::string& out_dir, const std::vector<ProduceRow>& rows);
std::vector<ProduceRow> read_produce_table(const std::string& out_dir);  // empty if none
std::string produce_csv(const std::vector<ProduceRow>& rows);
std::string produce_markdown(const std::vector<ProduceRow>& rows);

// "1 h 05 min", "3.2 min", "12 s".
std::string human_duration(double seconds);

}  // namespace myxo
