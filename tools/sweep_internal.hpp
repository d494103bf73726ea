#pragma once
// Pieces of the sweep tool shared by its files (not installed; myxo/sweep.hpp is the interface):
// sweep_spec.cpp reads and expands the spec, sweep.cpp runs it, sweep_table.cpp writes the
// table and the plot.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "myxo/scenario.hpp"
#include "myxo/sweep.hpp"

namespace myxo::sweep_detail {

// Throws ScenarioError("origin: key: problem; allowed: allowed"), one line.
[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& problem,
                       const std::string& allowed = "");

// Display text of a value: a TOML string unquoted, anything else as given.
std::string display_text(const std::string& text);

// Analysis orientation name of a spec's orientation ("pole" -> "pole_to_pole"); "" if unknown.
std::string orientation_name(const std::string& o);

// The user unit of a scenario key, from the scenario schema ("" = none).
std::string unit_of(const std::string& key);

// One expanded run with the axis value texts (for overrides) next to the row.
struct Job {
  SweepRow row;
  std::vector<std::pair<std::string, std::string>> values;  // key -> TOML value text
};

// The runs of a spec in table order (first axis slowest, seeds innermost), status "pending".
std::vector<Job> expand_jobs(const SweepSpec& spec, const std::string& out_dir);

// check_sweep, then expand_jobs, then a check that the run directories are distinct.
std::vector<Job> checked_jobs(const SweepSpec& spec, const std::string& out_dir);

// --- one run (sweep.cpp); the local runner and a Slurm array task share these ---
std::string read_text(const std::filesystem::path& p);

// The scenario of one run: base + sets + axis values + seed, one thread.
Scenario run_scenario_of(const SweepSpec& spec, const std::vector<std::pair<std::string, std::string>>& values,
                         uint64_t seed);

// Runs (or resumes, or re-reads) one job and analyses it; fills job.row. Throws on failure,
// RunInterrupted on a signal; an unstable run's row is marked failed (skipped).
void run_one(const SweepSpec& spec, Job& job);

// Fills the measures of a finished, analysed run from its files.
void read_measures(SweepRow& row, const std::filesystem::path& dir, const std::string& orientation);

// summary.json's status ("running", "complete", "failed", ...) and error; {"", ""} when unreadable.
std::pair<std::string, std::string> summary_status(const std::filesystem::path& dir);

// True when analysis/analysis.json was made with the spec's skip and orientation.
bool analysis_current(const std::filesystem::path& dir, const SweepSpec& spec);

// status "failed: <msg>" (one line) and NaN measures.
void mark_failed(SweepRow& r, const std::string& msg);

// table.csv's text: the header and one row per job.
std::string table_text(const SweepSpec& spec, const std::vector<Job>& jobs);

// out_dir/<first axis>.dat and, with gnuplot, .png (final alignment vs the first axis); nothing
// when the first axis is not numeric or no run finished. gnuplot missing or failing: a note.
void plot_sweep(const SweepSpec& spec, const std::vector<Job>& jobs, const std::filesystem::path& out_dir);

}  // namespace myxo::sweep_detail
