// Work-precision runner (myxo/precision.hpp): CSV columns and values for a tiny scene, option
// checks, the deterministic-scene rule, the shipped precision scenarios, and the driver's W/4
// retry (docs/NUMERICS.md: rosenbrock at atol 2.5e-9 on the two-cell collision).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/analysis.hpp"
#include "myxo/init.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/precision.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;
namespace fs = std::filesystem;

namespace {

// Six rigid reversing cells in an 11 um periodic box (demo density), 3 simulated s.
Scenario tiny() {
  Scenario s = parse_scenario(R"(
seed = 4
threads = 1
[cell]
k_angular = 1e-15
[reversal]
mean = 0.02
sd = 0.005
[domain]
kind = "periodic"
density = 5e6
[init]
kind = "random"
cells = 6
[output]
duration = 0.05
frame_interval = 0.01
)",
                              "tiny.toml");
  return s;
}

PrecisionOptions tiny_options() {
  PrecisionOptions o;
  o.integrators = {"dopri5", "rosenbrock"};
  o.atols = {2.5e-9};
  o.reference_atol = 2.5e-11;
  o.horizon = 1.0;
  o.seeds = 2;
  return o;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// Rows of a CSV as column name -> text.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    REQUIRE(cells.size() == head.size());
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < head.size(); ++i) row[head[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

bool finite_number(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(v);
}

}  // namespace

TEST_CASE("precision: tiny scene, CSV columns present and finite") {
  const test::Scratch dir("myxo_precision_");
  const PrecisionReport rep = run_precision(tiny(), tiny_options());
  REQUIRE(rep.rows.size() == 3);  // reference, dopri5, rosenbrock
  CHECK(rep.seeds.size() == 2);
  CHECK_FALSE(rep.deterministic);
  CHECK(rep.runs.size() == 6);
  write_precision_csv(rep, dir("precision.csv"));
  write_precision_runs_csv(rep, dir("precision_runs.csv"));
  const auto rows = read_csv(dir("precision.csv"));
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].at("role") == "reference");
  const char* numeric[] = {"atol_m", "seeds", "failed_seeds", "wall_s", "cpu_s", "accepted_steps", "rejected_steps",
                           "rhs_evaluations", "w4_retries", "horizon_s", "speed_over_vb_mean", "speed_over_vb_ci95",
                           "alignment_C_mean", "alignment_C_ci95", "clustered_fraction_mean",
                           "clustered_fraction_ci95", "power_residual_rel", "power_residual_rel_max",
                           "power_quadrature_rel"};
  const char* against_reference[] = {"pos_err_max_um", "pos_err_rms_um", "pos_err_max_norev_um", "speed_over_vb_err",
                                     "speed_err_below_seed_spread", "alignment_C_err",
                                     "alignment_err_below_seed_spread", "clustered_fraction_err",
                                     "clustered_err_below_seed_spread"};
  for (const auto& row : rows) {
    CAPTURE(row.at("integrator"));
    for (const char* c : numeric) {
      CAPTURE(c);
      CHECK(finite_number(row.at(c)));
    }
    CHECK(row.at("error").empty());
    CHECK(row.at("failed_seeds") == "0");
    if (row.at("role") == "reference") continue;
    for (const char* c : against_reference) {
      CAPTURE(c);
      CHECK(finite_number(row.at(c)));
    }
    CHECK(std::stod(row.at("pos_err_max_um")) > 0);
    CHECK(std::stod(row.at("pos_err_max_um")) < 1.0);  // um, 1 s after the same start
    CHECK(std::stod(row.at("pos_err_rms_um")) <= std::stod(row.at("pos_err_max_um")));
    const std::string b = row.at("speed_err_below_seed_spread");
    CHECK((b == "0" || b == "1"));
  }
  // The reference's ensemble: two different random starts, a spread > 0.
  CHECK(std::stod(rows[0].at("speed_over_vb_ci95")) > 0);
  CHECK(std::stod(rows[0].at("speed_over_vb_mean")) == doctest::Approx(1).epsilon(0.5));
  const auto runs = read_csv(dir("precision_runs.csv"));
  CHECK(runs.size() == 6);
  for (const auto& r : runs)
    for (const char* c : {"wall_s", "accepted_steps", "dissipated_J", "power_residual_rel", "speed_over_vb",
                          "clustered_fraction"}) {
      CAPTURE(c);
      CHECK(finite_number(r.at(c)));
    }
  CHECK(precision_table(rep).find("rosenbrock") != std::string::npos);
  // Read back for a replot: the same rows.
  write_precision_meta(rep, dir("precision.json"));
  const PrecisionReport back = read_precision(dir.dir.string());
  REQUIRE(back.rows.size() == rep.rows.size());
  CHECK(back.scenario == rep.scenario);
  CHECK(back.seeds == rep.seeds);
  CHECK(back.cells == 6);
  for (size_t i = 0; i < rep.rows.size(); ++i) {
    CHECK(back.rows[i].integrator == rep.rows[i].integrator);
    CHECK(back.rows[i].reference == rep.rows[i].reference);
    CHECK(back.rows[i].wall_s == doctest::Approx(rep.rows[i].wall_s).epsilon(1e-5));
    CHECK(back.rows[i].speed_below == rep.rows[i].speed_below);
    CHECK(back.rows[i].clustered_below == rep.rows[i].clustered_below);
    CHECK(back.rows[i].clustered.mean == doctest::Approx(rep.rows[i].clustered.mean).epsilon(1e-8));
    CHECK(back.rows[i].power_rel == doctest::Approx(rep.rows[i].power_rel).epsilon(1e-5));
  }
  CHECK_THROWS_AS(read_precision(dir("missing")), std::runtime_error);
  // A precision.csv from before the clustered fraction (its four columns removed) still replots.
  {
    std::ifstream in(dir("precision.csv"));
    std::ostringstream old;
    for (std::string line; std::getline(in, line);) {
      std::vector<std::string> f = split(line);
      f.erase(f.begin() + 23, f.begin() + 27);  // clustered_fraction_mean .. clustered_err_below_seed_spread
      for (size_t i = 0; i < f.size(); ++i) old << (i ? "," : "") << f[i];
      old << "\n";
    }
    fs::create_directories(dir("old"));
    std::ofstream(dir("old/precision.csv")) << old.str();
    fs::copy_file(dir("precision.json"), dir("old/precision.json"));
  }
  REQUIRE(read_csv(dir("old/precision.csv")).at(0).count("clustered_fraction_mean") == 0);
  const PrecisionReport older = read_precision(dir("old"));
  REQUIRE(older.rows.size() == rep.rows.size());
  CHECK(std::isnan(older.rows[1].clustered.mean));
  CHECK(older.rows[1].speed_err == doctest::Approx(rep.rows[1].speed_err).epsilon(1e-5));
}

TEST_CASE("precision: the error of a run is measured against the reference of the same seed") {
  PrecisionOptions o = tiny_options();
  o.integrators = {"dopri5"};
  o.atols = {2.5e-11};  // = the reference: the same run, bit for bit
  o.seeds = 1;
  const PrecisionReport rep = run_precision(tiny(), o);
  const PrecisionRow& row = rep.rows.at(1);
  CHECK(row.pos_err_max_um == 0);
  CHECK(row.speed_err == 0);
  CHECK(row.alignment_err == 0);
  CHECK(row.clustered_err == 0);
  CHECK(row.accepted == rep.reference().accepted);
  CHECK(row.speed_below == -1);  // one seed of a random scene: no spread, undefined
}

TEST_CASE("precision: the clustered fraction is the time mean of thesis 4.2's over the frames") {
  // A packed aligned start (15 um: lanes of 3 cells, 0.5 um apart): every cell touches aligned
  // neighbours, so every cell is clustered at every frame.
  Scenario packed = parse_scenario(R"(
seed = 2
threads = 1
[reversal]
enabled = false
[domain]
kind = "periodic"
side = 15
[init]
kind = "aligned-packed"
cells = 60
[output]
duration = 0.02
frame_interval = 0.01
)",
                                   "packed.toml");
  PrecisionOptions o = tiny_options();
  o.integrators = {"dopri5"};
  o.seeds = 1;
  o.horizon = 0.02;
  const PrecisionReport rep = run_precision(packed, o);
  CHECK(rep.runs.at(0).clustered == 1.0);
  // Six random cells at the demo density: the mean over the frames of find_clusters, frame by frame.
  const Scenario s = tiny();
  const PrecisionReport r6 = run_precision(s, o);
  Simulation sim(s.model, initial_population(s, s.model), s.seed, 1);
  double sum = 0;
  int frames = 0;
  for (int k = 0; k <= 5; ++k) {
    sim.advance_to(k * s.output.frame_interval);
    sim.sync_point();
    sum += analysis::find_clusters(sim.frame(true)).clustered_fraction;
    ++frames;
  }
  REQUIRE(sum > 0);  // some cell is clustered at some frame: the comparison below can fail
  CHECK(r6.runs.at(0).frames == frames);
  CHECK(r6.runs.at(0).clustered == doctest::Approx(sum / frames).epsilon(1e-12));
}

TEST_CASE("precision: bad options are refused") {
  const Scenario s = tiny();
  PrecisionOptions o = tiny_options();
  o.horizon = 10;  // > output.duration = 3 s
  CHECK_THROWS_AS(run_precision(s, o), std::invalid_argument);
  o = tiny_options();
  o.integrators = {"euler"};
  CHECK_THROWS_AS(run_precision(s, o), std::invalid_argument);
  o = tiny_options();
  o.atols = {0};
  CHECK_THROWS_AS(run_precision(s, o), std::invalid_argument);
  o = tiny_options();
  o.seeds = 0;
  CHECK_THROWS_AS(run_precision(s, o), std::invalid_argument);
}

TEST_CASE("precision: a scene that does not use its seed runs one seed, with zero spread") {
  Scenario s = load_scenario(std::string(MYXO_SOURCE_DIR) + "/scenarios/precision/flailing-rear.toml");
  CHECK_FALSE(scenario_uses_seed(s));
  s.output.duration = 2;
  s.output.frame_interval = 1;
  PrecisionOptions o = tiny_options();
  o.integrators = {"rosenbrock"};
  o.seeds = 3;
  o.horizon = 1;
  const PrecisionReport rep = run_precision(s, o);
  CHECK(rep.deterministic);
  CHECK(rep.seeds.size() == 1);
  CHECK(rep.reference().speed.ci95 == 0);
  CHECK(std::isnan(rep.reference().alignment.mean));  // C needs two cells
  CHECK(rep.rows.at(1).speed_below == (rep.rows.at(1).speed_err == 0 ? 1 : 0));
  Scenario r = tiny();
  CHECK(scenario_uses_seed(r));
  r.model.reversal.enabled = false;
  CHECK(scenario_uses_seed(r));  // random start
}

TEST_CASE("precision: shipped precision scenarios parse and mark every value as thesis or chosen") {
  for (const char* name : {"flailing-rear", "collision"}) {
    const std::string path = std::string(MYXO_SOURCE_DIR) + "/scenarios/precision/" + name + ".toml";
    CAPTURE(path);
    Scenario s;
    REQUIRE_NOTHROW(s = load_scenario(path));
    CHECK_NOTHROW(validate(s));
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      const auto eq = line.find('=');
      if (line.empty() || line[0] == '#' || line[0] == '[' || eq == std::string::npos) continue;
      if (line.rfind("description", 0) == 0 || line.rfind("title", 0) == 0 || line.rfind("height", 0) == 0) continue;
      CAPTURE(line);
      CHECK((line.find("# thesis") != std::string::npos || line.find("# chosen") != std::string::npos));
    }
  }
  const Scenario f = load_scenario(std::string(MYXO_SOURCE_DIR) + "/scenarios/precision/flailing-rear.toml");
  CHECK(f.model.cell.k_a == 5e-18);
  CHECK(f.model.cell.engine == EngineKind::Rear);
}

// NUMERICS.md listed "rosenbrock at atol 2.5e-9 fails the driver's W/4 displacement check" on the
// two-cell collision (bench_integrators scene b). The driver now takes such a step again,
// shorter (Simulation::advance_to): the run completes and no accepted step moves a particle
// more than W/4.
TEST_CASE("W/4 bound: rosenbrock at atol 2.5e-9 on the two-cell collision retries shorter and completes") {
  ModelParams m;
  m.domain.periodic = false;
  m.reversal.enabled = false;
  m.solver.integrator = "rosenbrock";
  m.solver.atol = 2.5e-9;
  Rng rng(2);  // bench_integrators scene b: the cells touch from ~12 s
  Simulation sim(m, init::two_random(m.cell, 3e-6, rng), 7, 1);
  double worst = 0;
  sim.set_step_hook([&](const StepView& s) {
    for (Eigen::Index p = 0; p < s.r1.rows(); ++p) worst = std::max(worst, (s.r1.row(p) - s.r0.row(p)).norm());
  });
  CHECK_NOTHROW(sim.advance_to(60));
  MESSAGE("W/4 retries: " << sim.displacement_limited_steps() << ", largest accepted displacement "
                          << worst / m.cell.W << " W");
  CHECK(sim.time() == 60);
  CHECK(sim.displacement_limited_steps() >= 1);  // the check did trip (else this test proves nothing)
  CHECK(worst <= 0.25 * m.cell.W * (1 + 1e-9));
}
