// The pipeline end to end: scenario -> run -> trajectory; resume; file initial configurations.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "myxo/analyze.hpp"
#include "myxo/h5md.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/run_lock.hpp"

using namespace myxo;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  fs::path d = fs::path(MYXO_BINARY_DIR) / "test_pipeline" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A small reversing population: 12 cells, 30 simulated s, frames every 7.5 s.
Scenario small() {
  Scenario s = parse_scenario(R"(
seed = 3
threads = 1
[domain]
kind = "periodic"
side = 15
[init]
kind = "random"
cells = 12
[reversal]
mean = 0.3
sd = 0.05
[output]
duration = 0.5
frame_interval = 0.125
)",
                              "small.toml");
  return s;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

// 20 rods (N = 2) that glide freely, with contacts so stiff (k^c = 10 N/m) that the first contact
// needs steps far below the 1e-3 s floor: Dormand-Prince's step collapses at t = 1.87 s, after
// the frames at 0, 0.6, 1.2 and 1.8 s.
Scenario collapsing() {
  Scenario s = load_scenario(std::string(MYXO_SOURCE_DIR) + "/scenarios/demo.toml");
  apply_overrides(s, {"threads=1", "init.cells=20", "cell.particles=2", "cell.k_angular=1e-15", "cell.k_linear=1e-5",
                      "cell.k_contact=10", "solver.min_step=1e-3", "output.frame_interval=0.01",
                      "output.duration=1"});
  return s;
}

bool same_positions(const Frame& a, const Frame& b) {
  return a.position.size() == b.position.size() &&
         std::memcmp(a.position.data(), b.position.data(), a.position.size() * sizeof(double)) == 0 &&
         a.direction == b.direction;
}

}  // namespace

TEST_CASE("a run writes every frame, and a resumed run continues bit for bit") {
  const fs::path dir = scratch("resume");
  const Scenario s = small();
  RunOptions full;
  full.trajectory = (dir / "full.h5").string();
  full.summary = (dir / "full.json").string();
  const RunResult r = run_scenario(s, full);
  CHECK(r.frames == 5);
  CHECK(r.stats.reversals > 0);  // reversals happen, so the RNG state matters on resume

  // Interrupt after the third frame (the callback throws), then resume.
  RunOptions part;
  part.trajectory = (dir / "part.h5").string();
  int seen = 0;
  part.on_frame = [&](const Frame&, const Simulation&) {
    if (++seen == 3) throw std::runtime_error("stop");
  };
  CHECK_THROWS(run_scenario(s, part));
  {
    const TrajectoryReader cut(part.trajectory);
    CHECK(cut.frames() == 3);  // an interrupted run leaves a readable file with its finished frames
    CHECK(cut.has_checkpoint());
  }
  part.on_frame = nullptr;
  part.resume = true;
  const RunResult r2 = run_scenario(s, part);
  CHECK(r2.resumed);
  const TrajectoryReader a(full.trajectory), b(part.trajectory);
  REQUIRE(a.frames() == b.frames());
  for (int i = 0; i < a.frames(); ++i) {
    CAPTURE(i);
    CHECK(same_positions(a.read(i), b.read(i)));
  }
  // The summary says what ran.
  std::ifstream js(full.summary);
  const std::string text((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  CHECK(text.find("\"status\": \"complete\"") != std::string::npos);
  CHECK(text.find("\"accepted_steps\"") != std::string::npos);
}

TEST_CASE("resume refuses a trajectory written by another scenario") {
  const fs::path dir = scratch("refuse");
  Scenario s = small();
  RunOptions o;
  o.trajectory = (dir / "t.h5").string();
  run_scenario(s, o);
  apply_override(s, "cell.speed=5");
  o.resume = true;
  CHECK_THROWS_WITH_AS(run_scenario(s, o), doctest::Contains("different scenario"), std::runtime_error);
}

TEST_CASE("initial configurations from a CSV file and from an H5MD frame") {
  const fs::path dir = scratch("files");
  // Two 3-particle cells set up for a head-on collision, in um.
  {
    std::ofstream csv(dir / "cells.csv");
    csv << "cell,particle,x_um,y_um,direction\n"
        << "0,0,0,0,1\n0,1,-0.6,0,1\n0,2,-1.2,0,1\n"
        << "1,0,1.0,0.1,1\n1,1,1.6,0.1,1\n1,2,2.2,0.1,1\n";
  }
  Scenario s = parse_scenario(R"(
[cell]
particles = 3
length = 1.7
[domain]
kind = "open"
[init]
kind = "csv"
cells = 2
file = "cells.csv"
[reversal]
enabled = false
[output]
duration = 0.2
frame_interval = 0.1
)",
                              (dir / "collide.toml").string());
  const ModelParams m = s.model;
  const Population p = initial_population(s, m);
  REQUIRE(p.cells() == 2);
  CHECK(p.r(1, 0) == doctest::Approx(-0.6e-6));
  CHECK(p.ke[1] == 1);
  RunOptions o;
  o.trajectory = (dir / "collide.h5").string();
  run_scenario(s, o);

  // Branch a run from the last frame of that trajectory.
  Scenario b = s;
  apply_overrides(b, {"init.kind=h5md", "init.file=" + o.trajectory, "init.frame=-1"});
  const Population q = initial_population(b, b.model);
  const Frame last = TrajectoryReader(o.trajectory).read(-1);
  REQUIRE(q.particles() == 6);
  CHECK(q.r(0, 0) == last.position[0]);
  CHECK(q.r(5, 1) == last.position[11]);
}

TEST_CASE("a run that becomes unstable: summary \"failed\" with the message, the trajectory readable") {
  const fs::path dir = scratch("failed");
  RunOptions o;
  o.trajectory = (dir / "trajectory.h5").string();
  o.summary = (dir / "summary.json").string();
  std::string msg;
  try {
    run_scenario(collapsing(), o);
  } catch (const IntegrationError& e) {
    msg = e.what();
  }
  CAPTURE(msg);
  REQUIRE(msg.rfind("unstable at t = ", 0) == 0);
  CHECK(msg.find("step collapsed to") != std::string::npos);
  CHECK(msg.find(": cell ") != std::string::npos);
  CHECK(msg.find("largest force on it: ") != std::string::npos);
  const double t_fail = std::stod(msg.substr(16));
  CHECK(t_fail > 0.6);  // after some frames

  const nlohmann::json j = read_json(o.summary);
  CHECK(j["status"] == "failed");
  CHECK(j["error"] == msg);
  CHECK(j["timing"]["simulated_s"].get<double>() == doctest::Approx(t_fail).epsilon(1e-5));
  CHECK(j["timing"]["wall_s"].get<double>() > 0);  // counted although advance_to threw
  CHECK(j["counts"]["accepted_steps"].get<long>() > 0);

  const TrajectoryReader r(o.trajectory);
  REQUIRE(r.frames() >= 2);
  CHECK(r.frames() == j["counts"]["frames"].get<int>());
  CHECK(r.times().back() <= t_fail);
  for (double x : r.read(-1).position) CHECK(std::isfinite(x));
  analysis::AnalyzeOptions ao;  // what `myxo analyze` does
  ao.out_dir = (dir / "analysis").string();
  ao.plots = false;
  fs::create_directories(ao.out_dir);
  const analysis::AnalyzeSummary a = analysis::analyze_trajectory(o.trajectory, ao);
  CHECK(a.frames_total == r.frames());
}

TEST_CASE("wall_s_per_simulated_min after a resume: this invocation's wall time over its simulated time") {
  const fs::path dir = scratch("rate");
  const Scenario s = small();  // frames at 0, 7.5, 15, 22.5, 30 s
  RunOptions o;
  o.trajectory = (dir / "t.h5").string();
  o.summary = (dir / "summary.json").string();
  int seen = 0;
  o.on_frame = [&](const Frame&, const Simulation&) {
    if (++seen == 3) throw std::runtime_error("stop");  // after the frame at 15 s
  };
  CHECK_THROWS(run_scenario(s, o));
  const nlohmann::json first = read_json(o.summary)["timing"];
  CHECK(first["started_at_s"].get<double>() == 0);
  CHECK(first["simulated_s"].get<double>() == doctest::Approx(15));
  CHECK(first["wall_s_per_simulated_min"].get<double>() ==
        doctest::Approx(first["wall_s"].get<double>() / (15.0 / 60)));

  o.on_frame = nullptr;
  o.resume = true;
  const RunResult r = run_scenario(s, o);
  CHECK(r.started == doctest::Approx(15));
  const nlohmann::json t = read_json(o.summary)["timing"];
  CHECK(t["resumed"] == true);
  CHECK(t["started_at_s"].get<double>() == doctest::Approx(15));
  CHECK(t["simulated_s"].get<double>() == doctest::Approx(30));
  const double wall = t["wall_s"].get<double>();
  CHECK(wall > 0);
  CHECK(wall == doctest::Approx(r.stats.wall_seconds));
  // 15 simulated s in this invocation, not the run's 30.
  CHECK(t["wall_s_per_simulated_min"].get<double>() == doctest::Approx(wall / (15.0 / 60)));
}

// ---------------------------------------------------------------- reliability (issue 15)

TEST_CASE("run lock: one holder per folder, also across processes; the kernel drops a killed holder's") {
  const fs::path dir = scratch("lock");
  {
    const RunLock a(dir.string());
    CHECK_THROWS_WITH_AS(RunLock(dir.string()), doctest::Contains("another myxo run holds this folder"), RunLocked);
  }
  CHECK_NOTHROW(RunLock(dir.string()));  // released with the holder
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {  // holds the lock until killed
    try {
      const RunLock held(dir.string());
      if (::write(ready[1], "x", 1) != 1) ::_exit(2);
      for (;;) ::pause();
    } catch (...) {
      ::_exit(3);
    }
  }
  char c = 0;
  REQUIRE(::read(ready[0], &c, 1) == 1);
  CHECK_THROWS_AS(RunLock(dir.string()), RunLocked);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(ready[0]);
  ::close(ready[1]);
  CHECK_NOTHROW(RunLock(dir.string()));
}

TEST_CASE("RunOptions::stop is asked at every step: a stop mid-interval keeps the finished frames, the resume is bit for bit") {
  const fs::path dir = scratch("stop");
  const Scenario s = small();
  RunOptions full;
  full.trajectory = (dir / "full.h5").string();
  long steps = 0;
  full.stop = [&] { return ++steps < 0; };  // counts the asks: one per step attempt, one per frame
  const RunResult whole = run_scenario(s, full);
  REQUIRE(whole.frames == 5);
  REQUIRE(steps > 40);

  RunOptions o;
  o.trajectory = (dir / "t.h5").string();
  o.summary = (dir / "summary.json").string();
  long asked = 0;
  const long stop_at = steps * 5 / 8;  // in the third interval (1.25 of 2 frames' worth of asks past frame 1)
  o.stop = [&] { return ++asked == stop_at; };
  int frames_seen = 0;
  o.on_frame = [&](const Frame&, const Simulation&) { ++frames_seen; };
  const RunResult r = run_scenario(s, o);
  CHECK(r.interrupted);
  CHECK(asked == stop_at);  // stopped at the ask that said so, not at the next frame
  CHECK(r.frames == frames_seen);
  CHECK(r.frames >= 2);
  CHECK(r.frames <= 4);
  CHECK(run_status(dir.string()) == "interrupted");
  {
    const TrajectoryReader cut(o.trajectory);
    CHECK(cut.frames() == r.frames);
    CHECK(cut.has_checkpoint());
    CHECK(cut.checkpoint_frame() == r.frames - 1);
  }
  o.stop = nullptr;
  o.on_frame = nullptr;
  o.resume = true;
  const RunResult r2 = run_scenario(s, o);
  CHECK_FALSE(r2.interrupted);
  CHECK(r2.resumed);
  CHECK(run_status(dir.string()) == "complete");
  const TrajectoryReader a(full.trajectory), b(o.trajectory);
  REQUIRE(a.frames() == b.frames());
  for (int i = 0; i < a.frames(); ++i) {
    CAPTURE(i);
    CHECK(same_positions(a.read(i), b.read(i)));
  }
}

TEST_CASE("a write that fails stops the run with one line naming the file; the finished frames stay readable") {
  const fs::path dir = scratch("write_fails");
  const Scenario s = small();
  RunOptions o;
  o.trajectory = (dir / "t.h5").string();
  o.summary = (dir / "gone" / "summary.json").string();  // its folder is missing: the first summary fails
  std::string what;
  try {
    run_scenario(s, o);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  CHECK(what.find(o.summary + ": cannot write (No such file or directory)") == 0);
  CHECK(what.find("could not be written either") != std::string::npos);  // and says so
  CHECK(what.find('\n') == std::string::npos);
  const TrajectoryReader t(o.trajectory);  // closed: the frame written before the failure is there
  CHECK(t.frames() == 1);
  CHECK(t.has_checkpoint());
}

TEST_CASE("a refused resume writes nothing: scenario.toml keeps the run's scenario") {
  const fs::path dir = scratch("refused");
  Scenario s = small();
  RunOptions o;
  o.trajectory = (dir / "t.h5").string();
  o.scenario_copy = (dir / "scenario.toml").string();
  run_scenario(s, o);
  auto copy = [&] {
    std::ifstream in(o.scenario_copy);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string before = copy();
  CHECK(before.find("seed = 3") != std::string::npos);
  apply_override(s, "cell.speed=5");
  o.resume = true;
  CHECK_THROWS_WITH_AS(run_scenario(s, o), doctest::Contains("different scenario"), ScenarioError);
  CHECK(copy() == before);
}

TEST_CASE("CSV positions far outside a periodic box are an error naming the file and line") {
  const fs::path dir = scratch("far");
  {
    std::ofstream csv(dir / "cells.csv");
    csv << "cell,particle,x_um,y_um,direction\n0,0,1,1,1\n0,1,1000000,1,1\n";
  }
  const std::string text = "[cell]\nparticles = 2\n[domain]\nside = 15\n[init]\nkind = \"csv\"\ncells = 1\nfile = \"" +
                           (dir / "cells.csv").string() + "\"\n";
  const Scenario s = parse_scenario(text, (dir / "far.toml").string());
  CHECK_THROWS_WITH_AS(initial_population(s, s.model),
                       doctest::Contains("cells.csv:3: position (1000000, 1) um is far outside the periodic box; "
                                         "allowed: -150 .. 165 um"),
                       ScenarioError);
  Scenario open = s;
  apply_override(open, "domain.kind=open");  // an open plane has no box to be far from
  CHECK(initial_population(open, open.model).cells() == 1);
}
