// `myxo produce`, part 1: which scenarios, what each will cost (docs/GALLERY.md, "Estimate").
// The steps themselves run in produce_run.cpp; the table is written by produce_table.cpp.
#include "myxo/produce.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <thread>

#include <time.h>

#include <nlohmann/json.hpp>

#include "myxo/output.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/run_lock.hpp"
#include "myxo/scenario.hpp"
#include "myxo/units.hpp"
#include "produce_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;

std::string natural_key(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    if (std::isdigit(static_cast<unsigned char>(s[i]))) {
      size_t j = i;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      out += std::string(8 - std::min<size_t>(8, j - i), '0') + s.substr(i, j - i);
      i = j;
    } else {
      out += s[i++];
    }
  }
  return out;
}

std::vector<std::string> select_scenarios(const std::vector<std::string>& patterns_in) {
  const std::vector<std::string> patterns = patterns_in.empty() ? std::vector<std::string>{"movie-*"} : patterns_in;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(scenarios_dir()))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::vector<std::string> chosen;
  for (const auto& p : patterns) {
    bool any = false;
    for (const auto& n : names)
      if (fnmatch(p.c_str(), n.c_str(), 0) == 0) {
        any = true;
        if (std::find(chosen.begin(), chosen.end(), n) == chosen.end()) chosen.push_back(n);
      }
    if (!any)
      throw std::invalid_argument("produce: '" + p + "' matches no shipped scenario in " + scenarios_dir() +
                                  " (see `myxo list`)");
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const std::string& a, const std::string& b) { return natural_key(a) < natural_key(b); });
  return chosen;
}

double size_model_rate(int cells, int particles, int threads) {
  return kSizeModelRate * cells * particles / std::max(1, threads);
}

double post_cost(int frames, int cells) {
  // render (top view, H.264) plus poster plus analysis; bench_render: 10000 cells ~35 ms a frame
  return 4.0 + frames * (0.02 + 6e-6 * cells);  // 4 s: starting the three child processes
}

namespace produce_detail {

int chapter_of(const std::string& name) {
  if (name.rfind("movie-", 0) != 0) return 0;
  try {
    return std::stoi(name.substr(6));
  } catch (const std::exception&) {
    return 0;
  }
}

int threads_per_job(const ProduceOptions& o) {
  const int all = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, all / std::max(1, o.jobs));
}

Scenario scenario_for(const std::string& name, const ProduceOptions& o) {
  Scenario s = load_scenario((fs::path(scenarios_dir()) / (name + ".toml")).string());
  std::vector<std::string> sets = o.sets;
  if (o.duration_min > 0) sets.push_back("output.duration=" + output::number(o.duration_min, 17));
  if (!sets.empty()) apply_overrides(s, sets);
  return s;
}

nlohmann::json read_summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nlohmann::json::object();
  }
}

}  // namespace produce_detail

namespace {

using namespace produce_detail;

// Wall seconds per simulated minute from a short run: the scenario up to 2 simulated minutes,
// stopped at the first frame (every 1/400 of it) past `cap_s` wall seconds. 0 if it reached no simulated time.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Also sets cpu_rate: CPU seconds per thread per simulated minute (what an idle machine's wall rate would be).
double calibrate(Scenario s, int threads, double cap_s, const std::function<bool()>& user_stop, double& cpu_rate) {
  const double full_min = units::to_min(s.output.duration);
  const double cal_min = std::min(full_min, 2.0);
  apply_overrides(s, {"output.duration=" + output::number(cal_min, 17),
                      "output.frame_interval=" + output::number(cal_min / 400, 17)});
  s.threads = threads;
  RunOptions opt;
  const auto t0 = std::chrono::steady_clock::now();
  opt.stop = [&] {
    return (user_stop && user_stop()) ||
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > cap_s;
  };
  const double c0 = cpu_seconds();
  const RunResult r = run_scenario(s, opt);
  const double sim_min = units::to_min(r.simulated);
  cpu_rate = sim_min > 0 ? (cpu_seconds() - c0) / threads / sim_min : 0;
  return sim_min > 0 ? r.stats.wall_seconds / sim_min : 0;
}

}  // namespace

std::vector<ProduceRow> plan_produce(const ProduceOptions& o, std::function<void(const std::string&)> note) {
  const int threads = threads_per_job(o);
  std::vector<ProduceRow> rows;
  const std::vector<std::string> names = select_scenarios(o.patterns);
  std::string first_error;
  for (const std::string& name : names) {
    if (o.stop && o.stop()) break;  // Ctrl-C while planning: the rows so far
    ProduceRow r;
    r.name = name;
    r.chapter = chapter_of(name);
    Scenario s;
    try {  // a --set that one scenario refuses fails that movie; one that all refuse is bad input
      s = scenario_for(name, o);
    } catch (const ScenarioError& e) {
      if (first_error.empty()) first_error = e.what();
      r.status = std::string("failed: ") + e.what();
      rows.push_back(r);
      continue;
    }
    r.duration_min = units::to_min(s.output.duration);
    r.cells = s.init.cells;
    r.particles = s.model.cell.N;
    r.integrator = s.model.solver.integrator;
    r.atol_m = s.model.solver.atol;
    const fs::path dir = fs::path(o.out_dir) / name;
    const nlohmann::json sum = read_summary(dir);
    double done_min = 0, rate = 0;
    if (sum.contains("timing")) {
      done_min = units::to_min(sum["timing"].value("simulated_s", 0.0));
      const double inv_min = done_min - units::to_min(sum["timing"].value("started_at_s", 0.0));
      if (inv_min > 0) {
        rate = sum["timing"].value("wall_s_per_simulated_min", 0.0);
        r.estimate_from = "previous run";
      }
    }
    if (rate <= 0 && o.calibrate_s > 0 && sum.value("status", "") != "complete") {
      if (note) note("calibrating " + name + " (" + std::to_string(threads) + " threads, at most " +
                     human_duration(o.calibrate_s) + ")");
      try {
        const auto t0 = std::chrono::steady_clock::now();
        double cpu_rate = 0;
        rate = calibrate(s, threads, o.calibrate_s, o.stop, cpu_rate);
        r.estimate_from = "calibration";
        if (note)  // a busy machine: wall well above CPU per thread (the estimate keeps the wall rate)
          note("  " + output::number(rate, 3) + " s wall per simulated min, " + output::number(cpu_rate, 3) +
               " s CPU per thread (calibration took " +
               human_duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()) +
               " with the setup" + (rate > 1.5 * cpu_rate ? "; the machine is busy" : "") + ")");
      } catch (const std::exception& e) {  // the real run will fail and say why
        if (note) note(name + ": calibration failed: " + e.what());
      }
    }
    if (rate <= 0) {
      rate = size_model_rate(r.cells, r.particles, threads);
      if (r.estimate_from.empty()) r.estimate_from = "size model";
    }
    const double left_min = std::max(0.0, r.duration_min - done_min);
    const int frames = static_cast<int>(std::floor(r.duration_min / units::to_min(s.output.frame_interval) + 1e-9)) + 1;
    r.estimate_s = rate * left_min + post_cost(frames, r.cells);
    rows.push_back(r);
  }
  if (!first_error.empty() &&
      std::all_of(rows.begin(), rows.end(), [](const ProduceRow& r) { return r.status.rfind("failed", 0) == 0; }))
    throw ScenarioError(first_error);
  return rows;
}

std::string human_duration(double s) {
  char b[64];
  if (!std::isfinite(s)) return "?";
  if (s < 90)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 5400)
    std::snprintf(b, sizeof b, "%.1f min", s / 60);
  else
    std::snprintf(b, sizeof b, "%d h %02d min", static_cast<int>(s / 3600), static_cast<int>(std::fmod(s, 3600) / 60));
  return b;
}

}  // namespace myxo
