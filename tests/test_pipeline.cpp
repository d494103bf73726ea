// The pipeline end to end: scenario -> run -> trajectory; resume; file initial configurations.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "myxo/h5md.hpp"
#include "myxo/pipeline.hpp"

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
  const ModelParams m = resolve_model(s);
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
  const Population q = initial_population(b, resolve_model(b));
  const Frame last = TrajectoryReader(o.trajectory).read(-1);
  REQUIRE(q.particles() == 6);
  CHECK(q.r(0, 0) == last.position[0]);
  CHECK(q.r(5, 1) == last.position[11]);
}
