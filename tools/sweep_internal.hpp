#pragma once
// Pieces of the sweep tool shared by its files (not installed; myxo/sweep.hpp is the interface):
// sweep_spec.cpp reads and expands the spec, sweep.cpp runs it, sweep_table.cpp writes the
// table and the plot.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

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

// table.csv's text: the header and one row per job.
std::string table_text(const SweepSpec& spec, const std::vector<Job>& jobs);

// out_dir/<first axis>.dat and, with gnuplot, .png (final alignment vs the first axis); nothing
// when the first axis is not numeric or no run finished. gnuplot missing or failing: a note.
void plot_sweep(const SweepSpec& spec, const std::vector<Job>& jobs, const std::filesystem::path& out_dir);

}  // namespace myxo::sweep_detail
