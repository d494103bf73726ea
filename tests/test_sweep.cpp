// Sweep runner: spec parsing and errors, expansion order, a tiny real sweep, resume.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/pipeline.hpp"
#include "myxo/scenario.hpp"
#include "myxo/sweep.hpp"

#include "support/test_support.hpp"

using namespace myxo;
namespace fs = std::filesystem;

namespace {

// test::Scratch named after this file and a tag.
struct Scratch : test::Scratch {
  explicit Scratch(const std::string& tag) : test::Scratch("myxo_test_sweep_" + tag + "_") {}
};

std::string error_of(const std::string& path) {
  try {
    load_sweep(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

SweepSpec tiny() {
  SweepSpec s;
  s.scenario = "demo";
  s.sets = {"output.duration=0.2", "init.cells=5"};
  s.axes = {{"cell.bending", {"6.1e-22"}}};
  s.seeds = {1, 2};
  s.parallel = 2;
  return s;
}

}  // namespace

TEST_CASE("expansion: 2 axes x 2 values x 3 seeds, first axis slowest, seeds innermost") {
  SweepSpec s;
  s.scenario = "movie-2.6";
  s.axes = {{"cell.bending", {"1.2e-23", "6.1e-22"}}, {"cell.engine", {"distributed", "\"rear\""}}};
  s.seeds = {1, 2, 3};
  const std::vector<SweepRow> rows = expand_sweep(s, "/out");
  REQUIRE(rows.size() == 12);
  CHECK(rows[0].params.at("cell.bending") == "1.2e-23");
  CHECK(rows[0].params.at("cell.engine") == "distributed");
  CHECK(rows[0].seed == 1);
  CHECK(rows[1].seed == 2);
  CHECK(rows[2].seed == 3);
  CHECK(rows[3].params.at("cell.engine") == "rear");  // quoted TOML text is shown unquoted
  CHECK(rows[3].params.at("cell.bending") == "1.2e-23");
  CHECK(rows[3].seed == 1);
  CHECK(rows[6].params.at("cell.bending") == "6.1e-22");
  CHECK(rows[6].params.at("cell.engine") == "distributed");
  CHECK(rows[11].params.at("cell.engine") == "rear");
  CHECK(rows[11].seed == 3);
  CHECK(rows[0].dir == "/out/cell.bending=1.2e-23_cell.engine=distributed_seed=1");
  for (const SweepRow& r : rows) CHECK(r.status == "pending");
  // Deterministic and distinct directories.
  const std::vector<SweepRow> again = expand_sweep(s, "/out");
  for (size_t i = 0; i < rows.size(); ++i) {
    CHECK(again[i].dir == rows[i].dir);
    for (size_t j = i + 1; j < rows.size(); ++j) CHECK(rows[i].dir != rows[j].dir);
  }
  // No axes: one row per seed.
  s.axes.clear();
  CHECK(expand_sweep(s).size() == 3);
}

TEST_CASE("run names: sanitised, with a hash only when characters were replaced") {
  CHECK(sweep_run_name({{"reversal.mean", "8.8"}}, 4) == "reversal.mean=8.8_seed=4");
  const std::string a = sweep_run_name({{"output.title", "a b"}}, 1), b = sweep_run_name({{"output.title", "a/b"}}, 1);
  CHECK(a.find('/') == std::string::npos);
  CHECK(a.find(' ') == std::string::npos);
  CHECK(a != b);
}

TEST_CASE("load_sweep: file order of the axes, value texts, defaults") {
  Scratch d("load");
  const std::string p = d.write("s.toml",
                                "scenario = \"movie-2.6\"\nseeds = [3, 1]\nset = [\"output.duration=10\"]\n"
                                "skip = 1.5\norientation = \"leading\"\nparallel = 2\n[axes]\n"
                                "\"cell.engine\" = [\"rear\", \"distributed\"]\n\"cell.bending\" = [1.2e-23, 6.1e-22]\n"
                                "\"init.cells\" = [10, 20]\n");
  const SweepSpec s = load_sweep(p);
  CHECK(s.scenario == "movie-2.6");
  REQUIRE(s.axes.size() == 3);
  CHECK(s.axes[0].first == "cell.engine");  // file order, not alphabetical
  CHECK(s.axes[1].first == "cell.bending");
  CHECK(s.axes[2].first == "init.cells");
  CHECK(s.axes[0].second == std::vector<std::string>{"\"rear\"", "\"distributed\""});
  CHECK(s.axes[1].second == std::vector<std::string>{"1.2e-23", "6.1e-22"});
  CHECK(s.axes[2].second == std::vector<std::string>{"10", "20"});
  CHECK(s.seeds == std::vector<uint64_t>{3, 1});
  CHECK(s.sets == std::vector<std::string>{"output.duration=10"});
  CHECK(s.skip_min == 1.5);
  CHECK(s.orientation == "leading");
  CHECK(s.parallel == 2);
  CHECK(sweep_table_header(s) ==
        "run,cell.engine,cell.bending[J*m],init.cells[cells],seed,final_alignment[1],mean_alignment[1],"
        "mean_speed_over_vb[1],mean_max_cluster_size[cells],s_lead[um],s_trail[um],s_trail_over_s_lead[1],wall[s],skipped,status");

  // A scenario file next to the spec is found relative to the spec.
  fs::create_directories(d.dir / "sub");
  fs::copy_file(scenarios_dir() + "/demo.toml", d.dir / "sub" / "base.toml");
  std::ofstream(d.dir / "sub" / "r.toml") << "scenario = \"base.toml\"\nseeds = [1]\n";
  CHECK(load_sweep((d.dir / "sub" / "r.toml").string()).scenario == (d.dir / "sub" / "base.toml").string());
}

TEST_CASE("load_sweep: one-line errors naming the file and the key") {
  Scratch d("errors");
  const std::string head = "scenario = \"demo\"\nseeds = [1]\n";
  std::string e = error_of(d.write("unknown.toml", head + "paralel = 2\n"));
  CHECK(e.find("unknown.toml: paralel: unknown key") != std::string::npos);
  CHECK(e.find('\n') == std::string::npos);

  e = error_of(d.write("empty.toml", head + "[axes]\n\"cell.bending\" = []\n"));
  CHECK(e.find("empty.toml: axes.cell.bending: empty list") != std::string::npos);

  e = error_of(d.write("badkey.toml", head + "[axes]\n\"cell.sped\" = [1, 2]\n"));
  CHECK(e.find("badkey.toml: axes: cell.sped: unknown key (did you mean cell.speed?)") != std::string::npos);

  e = error_of(d.write("badval.toml", head + "[axes]\n\"cell.speed\" = [4, -1]\n"));
  CHECK(e.find("badval.toml: axes: cell.speed: -1 is out of range") != std::string::npos);

  e = error_of(d.write("badset.toml", head + "set = [\"output.duraton=3\"]\n"));
  CHECK(e.find("badset.toml: set: output.duraton: unknown key") != std::string::npos);

  e = error_of(d.write("noscen.toml", "seeds = [1]\n"));
  CHECK(e.find("noscen.toml: scenario: missing") != std::string::npos);

  e = error_of(d.write("badscen.toml", "scenario = \"no-such-scenario\"\n"));
  CHECK(e.find("badscen.toml: scenario: no-such-scenario: cannot open scenario file") != std::string::npos);

  e = error_of(d.write("seed.toml", head + "[axes]\nseed = [1, 2]\n"));
  CHECK(e.find("seed.toml: axes.seed:") != std::string::npos);

  e = error_of(d.write("dupseed.toml", "scenario = \"demo\"\nseeds = [1, 1]\n"));
  CHECK(e.find("dupseed.toml: seeds: duplicate seed 1") != std::string::npos);

  e = error_of(d.write("orient.toml", head + "orientation = \"nose\"\n"));
  CHECK(e.find("orient.toml: orientation: 'nose' is not allowed; allowed: pole, leading") != std::string::npos);

  e = error_of(d.write("negseed.toml", "scenario = \"demo\"\nseeds = [-1]\n"));
  CHECK(e.find("negseed.toml: seeds:") != std::string::npos);

  e = error_of(d.write("syntax.toml", "scenario = \n"));
  CHECK(e.find("syntax.toml:1:") != std::string::npos);

  e = error_of((d.dir / "missing.toml").string());
  CHECK(e.find("missing.toml: cannot open") != std::string::npos);

  // A built spec is checked by run_sweep too, before anything runs.
  SweepSpec s = tiny();
  s.axes = {{"cell.bending", {}}};
  CHECK_THROWS_AS(run_sweep(s, (d.dir / "never").string()), ScenarioError);
  CHECK(!fs::exists(d.dir / "never"));
}

TEST_CASE("shipped sweep specs load") {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(MYXO_SOURCE_DIR) / "scenarios" / "sweeps")) {
    if (e.path().extension() != ".toml") continue;
    CAPTURE(e.path().string());
    CHECK_NOTHROW(load_sweep(e.path().string()));
    ++n;
  }
  CHECK(n >= 1);
  const SweepSpec s = load_sweep(std::string(MYXO_SOURCE_DIR) + "/scenarios/sweeps/fig-2.6-small.toml");
  CHECK(expand_sweep(s).size() == 8);
  CHECK(s.axes[0].first == "cell.bending");
  CHECK(s.plot == "final_alignment");
  const SweepSpec f = load_sweep(std::string(MYXO_SOURCE_DIR) + "/scenarios/sweeps/fig-2.A.1.toml");
  CHECK(f.plot == "flailing_ratio");  // the plot key read from the file
  CHECK(expand_sweep(f).size() == 33);
  CHECK(expand_sweep(load_sweep(std::string(MYXO_SOURCE_DIR) + "/scenarios/sweeps/fig-2.6.toml")).size() == 48);
}

TEST_CASE("a tiny real sweep: table, resume skips, a deleted run is re-run, a partial run resumes") {
  Scratch d("run");
  const std::string out = (d.dir / "out").string();
  const SweepSpec spec = tiny();
  int callbacks = 0;
  const std::vector<SweepRow> first = run_sweep(spec, out, [&](const SweepRow&) { ++callbacks; });
  CHECK(callbacks == 2);
  REQUIRE(first.size() == 2);
  for (const SweepRow& r : first) {
    CAPTURE(r.status);
    CHECK(r.status == "complete");
    CHECK(!r.skipped);
    CHECK(std::isfinite(r.final_alignment));
    CHECK(r.final_alignment >= -1 - 1e-12);  // C = <cos 2 theta> in [-1, 1]
    CHECK(r.final_alignment <= 1 + 1e-12);
    CHECK(std::isfinite(r.mean_alignment));
    CHECK(r.mean_speed_over_vb > 0);
    CHECK(std::isfinite(r.mean_max_cluster_size));
    CHECK(r.wall_s >= 0);
    CHECK(fs::exists(fs::path(r.dir) / "trajectory.h5"));
    CHECK(fs::exists(fs::path(r.dir) / "analysis" / "analysis.json"));
    CHECK(fs::exists(fs::path(r.dir) / "analysis" / "timeseries.csv"));
    CHECK(fs::exists(fs::path(r.dir) / "scenario.toml"));
  }
  CHECK(first[0].seed == 1);
  CHECK(first[1].seed == 2);
  CHECK(first[0].final_alignment != first[1].final_alignment);  // the seeds differ

  const std::vector<std::string> table = lines_of(fs::path(out) / "table.csv");
  REQUIRE(table.size() == 3);
  CHECK(table[0] == sweep_table_header(spec));
  CHECK(table[1].rfind("cell.bending=6.1e-22_seed=1,6.1e-22,1,", 0) == 0);
  CHECK(table[1].find(",false,complete") != std::string::npos);
  CHECK(fs::exists(fs::path(out) / "cell.bending.dat"));
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) CHECK(fs::exists(fs::path(out) / "cell.bending.png"));

  // Second call: both skipped, identical measures.
  const std::vector<SweepRow> second = run_sweep(spec, out);
  REQUIRE(second.size() == 2);
  for (size_t i = 0; i < 2; ++i) {
    CHECK(second[i].skipped);
    CHECK(second[i].status == "complete");
    CHECK(second[i].final_alignment == first[i].final_alignment);
    CHECK(second[i].mean_alignment == first[i].mean_alignment);
    CHECK(second[i].mean_speed_over_vb == first[i].mean_speed_over_vb);
    CHECK(second[i].mean_max_cluster_size == first[i].mean_max_cluster_size);
    CHECK(second[i].wall_s == first[i].wall_s);
  }
  CHECK(lines_of(fs::path(out) / "table.csv")[1].find(",true,complete") != std::string::npos);

  // A run deleted from disk is run again (and gives the same numbers: same seed, one thread).
  fs::remove_all(first[1].dir);
  const std::vector<SweepRow> third = run_sweep(spec, out);
  CHECK(third[0].skipped);
  CHECK(!third[1].skipped);
  CHECK(third[1].status == "complete");
  CHECK(fs::exists(fs::path(first[1].dir) / "trajectory.h5"));
  CHECK(third[1].final_alignment == first[1].final_alignment);

  // A partial run (stopped after its first frame) is resumed from its checkpoint.
  fs::remove_all(first[0].dir);
  fs::create_directories(first[0].dir);
  {
    Scenario s = load_scenario("demo");
    apply_overrides(s, {"output.duration=0.2", "init.cells=5", "cell.bending=6.1e-22", "seed=1"});
    s.threads = 1;
    RunOptions o;
    o.trajectory = (fs::path(first[0].dir) / "trajectory.h5").string();
    o.summary = (fs::path(first[0].dir) / "summary.json").string();
    o.needs.velocity = true;
    int frames = 0;
    o.on_frame = [&](const Frame&, const Simulation&) {
      if (++frames == 2) throw std::runtime_error("stop");
    };
    CHECK_THROWS(run_scenario(s, o));
  }
  const std::vector<SweepRow> fifth = run_sweep(spec, out);
  CHECK(!fifth[0].skipped);
  CHECK(fifth[0].status == "complete");
  CHECK(fifth[1].skipped);
  const nlohmann::json sj = nlohmann::json::parse(std::ifstream(fs::path(first[0].dir) / "summary.json"));
  CHECK(sj["status"] == "complete");
  CHECK(sj["timing"]["resumed"] == true);
  CHECK(fifth[0].final_alignment == doctest::Approx(first[0].final_alignment).epsilon(1e-9));

  // Different analysis options: simulations reused, analysis redone.
  SweepSpec leading = spec;
  leading.orientation = "leading";
  const std::vector<SweepRow> fourth = run_sweep(leading, out);
  for (const SweepRow& r : fourth) {
    CHECK(!r.skipped);
    CHECK(r.status == "complete");
  }
  const nlohmann::json aj = nlohmann::json::parse(std::ifstream(fs::path(first[0].dir) / "analysis" / "analysis.json"));
  CHECK(aj["options"]["orientation"] == "leading_segment");

  // A changed fixed override does not silently reuse runs of the old scenario.
  SweepSpec changed = spec;
  changed.sets.push_back("reversal.mean=5");
  const std::vector<SweepRow> sixth = run_sweep(changed, out);
  for (const SweepRow& r : sixth) CHECK(r.status.rfind("failed: ", 0) == 0);
}

TEST_CASE("a failing run marks its row and the sweep goes on") {
  Scratch d("fail");
  SweepSpec spec = tiny();
  spec.skip_min = 100;  // longer than the runs: the analysis has no frame
  spec.parallel = 1;
  std::vector<SweepRow> rows;
  CHECK_NOTHROW(rows = run_sweep(spec, (d.dir / "out").string()));
  REQUIRE(rows.size() == 2);
  for (const SweepRow& r : rows) {
    CHECK(r.status.rfind("failed: ", 0) == 0);
    CHECK(std::isnan(r.final_alignment));
  }
  const std::vector<std::string> table = lines_of(d.dir / "out" / "table.csv");
  REQUIRE(table.size() == 3);
  CHECK(table[1].find("failed: ") != std::string::npos);
}

TEST_CASE("an unstable run is a failed row; a second call reports it from its summary and does not run it again") {
  Scratch d("unstable");
  SweepSpec spec;
  spec.scenario = "demo";
  // 20 free rods; at k^c = 10 N/m the first contact needs steps below the 1e-3 s floor (t ~ 1.9 s).
  spec.sets = {"output.duration=0.05", "output.frame_interval=0.01", "init.cells=20", "cell.particles=2",
               "cell.k_angular=1e-15", "cell.k_linear=1e-5", "solver.min_step=1e-3"};
  spec.axes = {{"cell.k_contact", {"6e-4", "10.0"}}};
  spec.seeds = {1};
  spec.parallel = 1;
  const std::string out = (d.dir / "out").string();
  std::vector<SweepRow> rows;
  CHECK_NOTHROW(rows = run_sweep(spec, out));
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].status == "complete");
  CAPTURE(rows[1].status);
  CHECK(rows[1].status.rfind("failed: unstable at t = ", 0) == 0);
  CHECK(rows[1].status.find("step collapsed") != std::string::npos);
  CHECK(!rows[1].skipped);
  CHECK(std::isnan(rows[1].final_alignment));
  const fs::path failed_dir = rows[1].dir;
  const nlohmann::json sj = nlohmann::json::parse(std::ifstream(failed_dir / "summary.json"));
  CHECK(sj["status"] == "failed");
  CHECK("failed: " + sj["error"].get<std::string>() == rows[1].status);
  const auto traj_time = fs::last_write_time(failed_dir / "trajectory.h5");
  const auto summary_time = fs::last_write_time(failed_dir / "summary.json");

  // Resume: both are finished (one complete, one failed); nothing runs again.
  const std::vector<SweepRow> again = run_sweep(spec, out);
  CHECK(again[0].skipped);
  CHECK(again[1].skipped);
  CHECK(again[1].status == rows[1].status);
  CHECK(std::isnan(again[1].final_alignment));
  CHECK(fs::last_write_time(failed_dir / "trajectory.h5") == traj_time);
  CHECK(fs::last_write_time(failed_dir / "summary.json") == summary_time);
  const std::vector<std::string> table = lines_of(fs::path(out) / "table.csv");
  REQUIRE(table.size() == 3);
  CHECK(table[2].find(",true,failed: unstable at t = ") != std::string::npos);

  // Deleting the run directory runs it again (and it fails the same way).
  fs::remove_all(failed_dir);
  const std::vector<SweepRow> third = run_sweep(spec, out);
  CHECK(!third[1].skipped);
  CHECK(third[1].status == rows[1].status);
}

// Thesis Fig 2.A.1: the trailing particle of a flailing rear-engine cell travels much farther
// than the leading one; a stiff cell's two ends travel the same path, v_b t long.
TEST_CASE("flailing measure: s_t/s_l in the table and the plot of a flailing_ratio sweep") {
  Scratch d("flailing");
  const std::string out = (d.dir / "out").string();
  SweepSpec spec;
  spec.scenario = (fs::path(scenarios_dir()) / "precision" / "flailing-rear.toml").string();
  spec.sets = {"output.duration=1", "output.frame_interval=0.016666666666666666"};  // 1 s frames
  spec.skip_min = 0.5;
  spec.plot = "flailing_ratio";
  spec.axes = {{"cell.k_angular", {"5e-18", "1e-15"}}};  // B = 3e-24 (flails), 6e-22 J*m (straight)
  spec.parallel = 2;
  const std::vector<SweepRow> rows = run_sweep(spec, out);
  REQUIRE(rows.size() == 2);
  for (const SweepRow& r : rows) REQUIRE(r.status == "complete");
  CHECK(rows[0].flailing_ratio > 1.05);  // measured: 21.7 (s_l 0.28 um, s_t 6.0 um over 30 s)
  CHECK(rows[0].s_trail > 5 * rows[0].s_lead);
  CHECK(rows[1].flailing_ratio == doctest::Approx(1.0).epsilon(0.01));
  CHECK(rows[1].s_lead == doctest::Approx(4e-6 / 60 * 30).epsilon(0.05));  // v_b = 4 um/min for 30 s
  CHECK(rows[1].flailing_ratio == rows[1].s_trail / rows[1].s_lead);
  // Direct on the file: the skip counts (the whole run is longer), and the rows were made with it.
  const FlailingPaths all = flailing_paths((fs::path(rows[1].dir) / "trajectory.h5").string());
  CHECK(all.intervals == 60);
  CHECK(all.s_lead_m == doctest::Approx(2 * rows[1].s_lead).epsilon(0.05));
  const FlailingPaths late = flailing_paths((fs::path(rows[1].dir) / "trajectory.h5").string(), 30);
  CHECK(late.intervals == 30);
  CHECK(late.s_lead_m == rows[1].s_lead);

  const std::vector<std::string> table = lines_of(fs::path(out) / "table.csv");
  REQUIRE(table.size() == 3);
  CHECK(table[0].find(",s_lead[um],s_trail[um],s_trail_over_s_lead[1],wall[s],") != std::string::npos);
  const std::vector<std::string> dat = lines_of(fs::path(out) / "cell.k_angular.dat");
  REQUIRE(dat.size() >= 4);
  CHECK(dat[0] == "# cell.k_angular flailing_ratio_mean flailing_ratio_min flailing_ratio_max seeds");
  CHECK(dat[2].rfind("5e-18 ", 0) == 0);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    CHECK(fs::exists(fs::path(out) / "cell.k_angular.png"));
    std::ifstream gp(fs::path(out) / "cell.k_angular.png.gp");
    std::stringstream b;
    b << gp.rdbuf();
    CHECK(b.str().find("1.05 with lines") != std::string::npos);
  }
  spec.plot = "alignment";
  CHECK_THROWS_WITH_AS(check_sweep(spec, "s.toml"), "s.toml: plot: 'alignment' is not allowed; allowed: final_alignment, flailing_ratio",
                       ScenarioError);
}
