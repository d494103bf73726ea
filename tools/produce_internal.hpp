#pragma once
// Shared by produce.cpp, produce_run.cpp, produce_table.cpp and gallery*.cpp.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "myxo/produce.hpp"
#include "myxo/scenario.hpp"

namespace myxo::produce_detail {

int chapter_of(const std::string& name);  // movie-<c>.<n> -> c; 0 otherwise
int threads_per_job(const ProduceOptions& o);
// The shipped scenario `name` with the options' --set and --duration applied.
Scenario scenario_for(const std::string& name, const ProduceOptions& o);
// dir/summary.json parsed; an empty object if missing or unreadable.
nlohmann::json read_summary(const std::filesystem::path& dir);

// Analysis options of a chapter: Chapter 4 measures leading-segment orientation after the first
// hour (thesis 4.2), the others pole-to-pole from the start.
struct AnalysisChoice {
  std::string orientation = "pole";
  double skip_min = 0;
  std::string plot = "alignment.png";  // the plot the gallery shows
  std::string measure = "alignment C over time";
};
AnalysisChoice analysis_choice(int chapter, int cells, double duration_min);

}  // namespace myxo::produce_detail
