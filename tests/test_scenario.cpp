// Scenario files: parsing, unit conversion, errors, overrides.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/force_law.hpp"
#include "myxo/model.hpp"
#include "myxo/scenario.hpp"
#include "myxo/units.hpp"

using namespace myxo;
namespace fs = std::filesystem;

namespace {
// B as the scenario asked for it (cell.bending, J*m), 0 when it gave cell.k_angular.
double bending_B(const myxo::Scenario& s) {
  const auto it = s.model.law_values.find("cell.bending");
  return it == s.model.law_values.end() ? 0.0 : it->second;
}


std::string shipped_dir() { return std::string(MYXO_SOURCE_DIR) + "/scenarios"; }

// The error message of parsing `text` as `origin` ("" if it parses).
std::string error_of(const std::string& text, const std::string& origin = "scenarios/x.toml") {
  try {
    parse_scenario(text, origin);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string override_error(Scenario s, const std::string& assignment) {
  try {
    apply_override(s, assignment);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

bool one_line(const std::string& s) { return s.find('\n') == std::string::npos; }

std::vector<fs::path> shipped_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(shipped_dir()))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  return files;
}

}  // namespace

TEST_CASE("scenario: every shipped scenario parses and validates") {
  std::set<std::string> names;
  for (const fs::path& p : shipped_files()) {
    CAPTURE(p.string());
    Scenario s;
    REQUIRE_NOTHROW(s = load_scenario(p.string()));
    CHECK_NOTHROW(validate(s));
    CHECK(s.name == p.stem().string());
    CHECK_FALSE(s.description.empty());
    CHECK(one_line(s.description));
    CHECK_FALSE(s.resolved_toml.empty());
    // The stored record parses back to the same scenario.
    Scenario again = parse_scenario(s.resolved_toml, p.string());
    CHECK(again.model.cell.v_b == s.model.cell.v_b);
    CHECK(again.model.domain.side == s.model.domain.side);
    CHECK(bending_B(again) == bending_B(s));
    CHECK(again.output.duration == s.output.duration);
    names.insert(s.name);
  }
  CHECK(names.count("demo") == 1);
  for (int i = 1; i <= 10; ++i) CHECK(names.count("movie-2." + std::to_string(i)) == 1);
}

TEST_CASE("scenario: every shipped packed aligned start is jittered (MODEL.md D75)") {
  // Without it the lanes are exactly symmetric: straight cells of any bending stiffness run the
  // same trajectory (Movies 5.20 and 5.23 were 2.6e-22 m apart after 15 s).
  int packed = 0;
  for (const fs::path& p : shipped_files()) {
    const Scenario s = load_scenario(p.string());
    if (s.init.kind != InitKind::AlignedPacked) continue;
    CAPTURE(p.string());
    ++packed;
    CHECK(s.init.jitter > 0);
  }
  CHECK(packed == 15);  // 2.9, 2.10, 4.1-4.5, 5.20-5.27
}

TEST_CASE("scenario: shipped movies carry the thesis parameters (MOVIES.md)") {
  auto load = [](const std::string& n) { return load_scenario(shipped_dir() + "/" + n + ".toml"); };
  struct Row {
    const char* name;
    int cells;
    EngineKind engine;
    double B;
    InitKind init;
    bool periodic;
    bool reversing;
    double side_um;       // periodic only
    double duration_min;  // 0: not stated
  };
  const Row rows[] = {
      {"movie-2.1", 1, EngineKind::Distributed, 1.2e-23, InitKind::Straight, false, false, 0, 0},
      {"movie-2.2", 1, EngineKind::Rear, 1.2e-23, InitKind::Straight, false, false, 0, 0},
      {"movie-2.3", 1, EngineKind::Rear, 3.1e-24, InitKind::Straight, false, false, 0, 0},
      {"movie-2.4", 2, EngineKind::Distributed, 6.1e-22, InitKind::TwoRandom, false, false, 0, 5},
      {"movie-2.5", 2, EngineKind::Distributed, 7.0e-25, InitKind::TwoRandom, false, false, 0, 5},
      {"movie-2.6", 500, EngineKind::Distributed, 6.1e-22, InitKind::Random, true, true, 100, 240},
      {"movie-2.7", 500, EngineKind::Distributed, 1.2e-23, InitKind::Random, true, true, 100, 240},
      {"movie-2.8", 500, EngineKind::Distributed, 1.2e-23, InitKind::AlignedRandom, true, true, 100,
       240},
      {"movie-2.9", 490, EngineKind::Distributed, 6.1e-22, InitKind::AlignedPacked, true, true, 35,
       240},
      {"movie-2.10", 490, EngineKind::Distributed, 1.2e-23, InitKind::AlignedPacked, true, true, 35,
       240},
  };
  for (const Row& r : rows) {
    CAPTURE(r.name);
    Scenario s = load(r.name);
    CHECK(s.init.cells == r.cells);
    CHECK(s.model.cell.engine == r.engine);
    CHECK(bending_B(s) == doctest::Approx(r.B));
    CHECK(s.init.kind == r.init);
    CHECK(s.model.domain.periodic == r.periodic);
    CHECK(s.model.reversal.enabled == r.reversing);
    if (r.periodic) CHECK(s.model.domain.side == doctest::Approx(r.side_um * 1e-6));
    if (r.duration_min > 0) CHECK(s.output.duration == doctest::Approx(r.duration_min * 60));
    // Table 2.1 / Chapter 2.
    CHECK(s.model.cell.k_c == doctest::Approx(6e-4));
    CHECK(s.model.cell.F_e == doctest::Approx(100e-12));
    CHECK(s.model.cell.N == 10);
    CHECK(s.model.solver.atol == doctest::Approx(2.5e-10));
    CHECK(s.model.bending_limiter);
    CHECK(s.model.reversal.mean == doctest::Approx(8.8 * 60));
    CHECK(s.model.reversal.sd == doctest::Approx(2.1 * 60));
  }
  // Fig 2.3: Movies 2.4 and 2.5 start from the same configuration.
  CHECK(load("movie-2.4").seed == load("movie-2.5").seed);
  CHECK(load("movie-2.1").init.offset_fraction == doctest::Approx(0.01));
}

TEST_CASE("scenario: shipped files mark every value as thesis or chosen") {
  for (const fs::path& p : shipped_files()) {
    std::ifstream in(p);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      auto eq = line.find('=');
      if (line.empty() || line[0] == '#' || line[0] == '[' || eq == std::string::npos) continue;
      if (line.rfind("description", 0) == 0 || line.rfind("title", 0) == 0 ||
          line.rfind("height", 0) == 0)
        continue;  // self-describing, or covered by the width comment
      CAPTURE(p.filename().string() + ":" + std::to_string(n) + ": " + line);
      CHECK((contains(line, "# thesis") || contains(line, "# chosen")));
    }
  }
}

TEST_CASE("scenario: user units convert to SI") {
  Scenario s = parse_scenario(R"(
[cell]
speed = 4.0
engine_force = 20
length = 4
width = 0.4
bending = 1.2e-23
[reversal]
mean = 10
sd = 0.5
[domain]
density = 5e6
[init]
cells = 500
angle = 90
[output]
duration = 240
frame_interval = 0.5
)",
                              "t.toml");
  CHECK(s.model.cell.v_b == doctest::Approx(6.667e-8).epsilon(1e-3));
  CHECK(s.model.cell.v_b == doctest::Approx(4e-6 / 60));
  CHECK(s.model.cell.F_e == doctest::Approx(20e-12));
  CHECK(s.model.cell.L == doctest::Approx(4e-6));
  CHECK(s.model.cell.W == doctest::Approx(0.4e-6));
  CHECK(bending_B(s) == doctest::Approx(1.2e-23));
  CHECK(s.model.reversal.mean == doctest::Approx(600));
  CHECK(s.model.reversal.sd == doctest::Approx(30));
  CHECK(s.model.domain.side == doctest::Approx(100e-6));  // sqrt(500 / 5e6 cm^-2)
  CHECK(s.init.angle == doctest::Approx(M_PI / 2));
  CHECK(s.output.duration == doctest::Approx(4 * 3600));
  CHECK(s.output.frame_interval == doctest::Approx(30));

  Scenario h = parse_scenario("[domain]\ndensity = 4e7\n[init]\ncells = 490\n", "h.toml");
  CHECK(h.model.domain.side == doctest::Approx(35e-6));

  Scenario k = parse_scenario("[cell]\nk_angular = 3e-16\n", "k.toml");
  CHECK(k.model.cell.k_a == doctest::Approx(3e-16));
  CHECK(bending_B(k) == 0);

  Scenario c = parse_scenario(
      "[output]\nview = \"perspective\"\ncamera_x = 12\ncamera_y = -3\ncamera_extent = 40\ncamera_elevation = 60\n",
      "c.toml");
  CHECK(c.output.view == "perspective");
  CHECK(c.output.camera_x == doctest::Approx(12e-6));
  CHECK(c.output.camera_y == doctest::Approx(-3e-6));
  CHECK(c.output.camera_extent == doctest::Approx(40e-6));
  CHECK(c.output.camera_elevation == doctest::Approx(M_PI / 3));
  Scenario d = parse_scenario("", "d.toml");  // automatic camera
  CHECK(d.output.view == "top");
  CHECK(std::isnan(d.output.camera_x));
  CHECK(std::isnan(d.output.camera_y));
  CHECK(d.output.camera_extent == 0);
  CHECK(d.output.camera_elevation == doctest::Approx(35 * M_PI / 180));
}

TEST_CASE("scenario: an empty file gives the thesis Chapter 2 defaults") {
  Scenario s = parse_scenario("", "empty.toml");
  const ModelParams def;
  CHECK(s.model.cell.L == def.cell.L);
  CHECK(s.model.cell.k_c == def.cell.k_c);
  CHECK(s.model.cell.k_a == def.cell.k_a);
  CHECK(s.model.reversal.mean == def.reversal.mean);
  CHECK(s.model.solver.atol == def.solver.atol);
  CHECK(s.init.cells == 500);
  CHECK(s.model.domain.periodic);
  CHECK(s.model.domain.side == doctest::Approx(100e-6));
  CHECK(s.output.duration == doctest::Approx(4 * 3600));
  CHECK(s.name == "empty");
}

TEST_CASE("scenario: unknown keys and tables are errors naming file and key") {
  std::string e = error_of("[cell]\nsped = 4\n");
  CHECK(contains(e, "scenarios/x.toml: cell.sped: unknown key"));
  CHECK(contains(e, "did you mean cell.speed?"));
  CHECK(one_line(e));

  e = error_of("[lateral]\nforce = 2\n");
  CHECK(contains(e, "scenarios/x.toml: lateral: unknown table"));

  e = error_of("sede = 3\n");
  CHECK(contains(e, "scenarios/x.toml: sede: unknown key"));
  CHECK(contains(e, "did you mean seed?"));

  e = error_of("[output]\nspeed = 4\n");  // a key in the wrong table
  CHECK(contains(e, "output.speed: unknown key (did you mean cell.speed?)"));

  e = error_of("\"cell.speed\" = 5\n");  // a quoted key is not a dotted key
  CHECK(contains(e, "scenarios/x.toml: cell.speed: unknown key"));

  e = error_of("cell = 5\n");
  CHECK(contains(e, "scenarios/x.toml: cell: expected a table"));
}

TEST_CASE("scenario: wrong types are errors naming file and key") {
  std::string e = error_of("[cell]\nspeed = \"fast\"\n");
  CHECK(contains(e, "scenarios/x.toml: cell.speed: expected a number, got string"));
  CHECK(contains(e, "allowed: > 0 um/min"));
  e = error_of("[cell]\nparticles = 10.5\n");
  CHECK(contains(e, "scenarios/x.toml: cell.particles: expected an integer"));
  e = error_of("[reversal]\nenabled = 1\n");
  CHECK(contains(e, "scenarios/x.toml: reversal.enabled: expected a boolean"));
  e = error_of("[cell]\nengine = 3\n");
  CHECK(contains(e, "scenarios/x.toml: cell.engine: expected a string"));
  e = error_of("[cell]\nspeed = [4]\n");
  CHECK(contains(e, "scenarios/x.toml: cell.speed: expected a number, got array"));
  e = error_of("[cell]\nengine = \"front\"\n");
  CHECK(contains(e, "cell.engine: \"front\" is not a known value; allowed: distributed, rear"));
}

TEST_CASE("scenario: out-of-range values are errors naming file, key and range") {
  CHECK(error_of("[cell]\nspeed = -1\n") ==
        "scenarios/x.toml: cell.speed: -1 is out of range; allowed: > 0 um/min");
  CHECK(contains(error_of("[cell]\nparticles = 1\n"), "x.toml: cell.particles: 1 is out of range"));
  CHECK(contains(error_of("[cell]\nparticles = 101\n"), "cell.particles: 101 is out of range"));
  CHECK(contains(error_of("[cell]\nk_contact = 0\n"), "cell.k_contact: 0 is out of range"));
  CHECK(contains(error_of("[cell]\nengine_force = -5\n"), "cell.engine_force: -5 is out of range"));
  CHECK(contains(error_of("[cell]\nbending = -1e-23\n"), "cell.bending: -1e-23 is out of range"));
  CHECK(contains(error_of("[cell]\nbending = 1e-23\nk_angular = 1e-15\n"),
                 "cell.bending: given together with cell.k_angular"));
  CHECK(contains(error_of("[cell]\nwidth = 6\n"), "cell.length: 5 is out of range"));
  CHECK(contains(error_of("[cell]\nspeed = inf\n"), "cell.speed: inf is out of range"));
  CHECK(contains(error_of("[reversal]\nsd = -0.1\n"), "reversal.sd: -0.1 is out of range"));
  CHECK(error_of("[reversal]\nsd = 0\n").empty());
  CHECK(contains(error_of("[reversal]\nsd_fraction = -0.2\n"), "reversal.sd_fraction: -0.2 is out of range"));
  CHECK(contains(error_of("[reversal]\nsd = 1\nsd_fraction = 0.2\n"),
                 "reversal.sd: given together with reversal.sd_fraction"));
  CHECK(contains(error_of("[solver]\natol = 0\n"), "solver.atol: 0 is out of range"));
  CHECK(contains(error_of("[output]\nduration = 0\n"), "output.duration: 0 is out of range"));
  CHECK(contains(error_of("[output]\nduration = 1\nframe_interval = 2\n"),
                 "output.frame_interval: 2 is out of range"));
  CHECK(contains(error_of("[output]\nfps = 121\n"), "output.fps: 121 is out of range"));
  CHECK(error_of("[output]\nfps = 120\n").empty());
  CHECK(contains(error_of("[output]\nwidth = 1281\n"), "output.width: 1281 is out of range"));
  CHECK(contains(error_of("[output]\nheight = 8\n"), "output.height: 8 is out of range"));
  CHECK(contains(error_of("[init]\ncells = 0\n"), "init.cells: 0 is out of range"));
  CHECK(contains(error_of("[init]\nkind = \"straight\"\ncells = 2\n[domain]\nkind = \"open\"\n"),
                 "init.cells: 2 cells with init.kind = \"straight\"; allowed: 1 for straight"));
  CHECK(contains(error_of("[init]\nkind = \"two-random\"\ncells = 3\n[domain]\nkind = \"open\"\n"),
                 "init.cells: 3 cells with init.kind = \"two-random\""));
  CHECK(contains(error_of("[init]\nkind = \"csv\"\n"), "init.file: missing"));
  CHECK(contains(error_of("seed = -1\n"), "seed: -1 is out of range"));
  CHECK(contains(error_of("[domain]\nside = 100\ndensity = 5e6\n"),
                 "domain.side: given together with domain.density"));
  CHECK(contains(error_of("[domain]\ndensity = 0\n"), "domain.density: 0 is out of range"));
  CHECK(contains(error_of("[domain]\nside = 5\n"), "domain.side: 5 um is out of range"));
  CHECK(contains(error_of("[domain]\nkind = \"open\"\ndensity = 5e6\n"),
                 "domain.density: only for domain.kind = \"periodic\""));
  CHECK(contains(error_of("description = \"\"\"a\nb\"\"\"\n"), "description: contains a line break"));
  CHECK(error_of("[output]\nview = \"side\"\n") ==
        "scenarios/x.toml: output.view: \"side\" is not a known value; allowed: top, perspective, front");
  CHECK(error_of("[output]\ncamera_extent = 0\n") ==
        "scenarios/x.toml: output.camera_extent: 0 is out of range; allowed: > 0 um (side of the square shown; "
        "default: the domain)");
  CHECK(contains(error_of("[output]\ncamera_x = inf\n"), "output.camera_x: inf is out of range; allowed: finite um"));
  CHECK(contains(error_of("[output]\ncamera_elevation = 4\n"),
                 "output.camera_elevation: 4 is out of range; allowed: 5 .. 90 degrees"));
  CHECK(error_of("[output]\ncamera_elevation = 90\n").empty());
  CHECK(error_of("[init]\nsquare = 0\n") == "scenarios/x.toml: init.square: 0 is out of range; allowed: > 0 um");
  CHECK(parse_scenario("[init]\nsquare = 12\n", "s.toml").init.square == doctest::Approx(12e-6));
}

TEST_CASE("scenario: TOML syntax errors name file and line:column") {
  std::string e = error_of("seed = 1\n[cell\nspeed = 4\n", "bad.toml");
  CHECK(contains(e, "bad.toml:2:"));
  CHECK(contains(e, "TOML syntax error"));
  CHECK(one_line(e));
  e = error_of("seed = 1\nseed = 2\n", "dup.toml");
  CHECK(contains(e, "dup.toml:2:"));
}

TEST_CASE("scenario: load_scenario reports missing files and finds shipped names") {
  try {
    load_scenario("/nonexistent/dir/none.toml");
    CHECK_MESSAGE(false, "expected ScenarioError");
  } catch (const ScenarioError& e) {
    CHECK(contains(e.what(), "/nonexistent/dir/none.toml: cannot open"));
  }
  setenv("MYXO_SCENARIOS", shipped_dir().c_str(), 1);
  CHECK(scenarios_dir() == shipped_dir());
  CHECK(load_scenario("demo").name == "demo");
  CHECK(load_scenario("movie-2.6.toml").init.cells == 500);
  setenv("MYXO_SCENARIOS", "/nonexistent", 1);
  CHECK(scenarios_dir() == "/nonexistent");
  unsetenv("MYXO_SCENARIOS");
  CHECK(fs::equivalent(scenarios_dir(), shipped_dir()));
}

TEST_CASE("scenario: overrides change values, are validated and name --set") {
  Scenario s = load_scenario(shipped_dir() + "/demo.toml");
  apply_override(s, "cell.bending=1.2e-23");
  CHECK(bending_B(s) == doctest::Approx(1.2e-23));
  apply_override(s, "cell.speed = 2");
  CHECK(s.model.cell.v_b == doctest::Approx(2e-6 / 60));
  apply_override(s, "cell.engine=rear");  // bare word for an enum
  CHECK(s.model.cell.engine == EngineKind::Rear);
  apply_override(s, "output.colouring=\"plain\"");  // quoted works too
  CHECK(s.output.colouring == "plain");
  apply_override(s, "output.title=Hello world");
  CHECK(s.output.title == "Hello world");
  apply_override(s, "reversal.enabled=false");
  CHECK_FALSE(s.model.reversal.enabled);
  // sd as a fraction of the mean (thesis 4.2: 0.2 T_R) follows the mean; --set sd replaces it.
  apply_override(s, "reversal.sd_fraction=0.2");
  apply_override(s, "reversal.mean=15");
  CHECK(s.model.reversal.sd == doctest::Approx(0.2 * 15 * 60));
  apply_override(s, "reversal.sd=1");
  CHECK(s.model.reversal.sd == doctest::Approx(60));
  CHECK(s.name == "demo");
  CHECK(contains(s.resolved_toml, "1.2e-23"));

  // Density stays the rule: more cells -> bigger domain.
  apply_override(s, "init.cells=500");
  CHECK(s.model.domain.side == doctest::Approx(100e-6));
  // A side replaces the density (and k_angular replaces bending).
  apply_override(s, "domain.side=50");
  CHECK(s.model.domain.side == doctest::Approx(50e-6));
  apply_override(s, "domain.density=4e7");
  CHECK(s.model.domain.side == doctest::Approx(std::sqrt(500 / 4e11)));
  apply_override(s, "cell.k_angular=1e-16");
  CHECK(bending_B(s) == 0);
  CHECK(s.model.cell.k_a == doctest::Approx(1e-16));
  // A new table is created when needed.
  Scenario e = parse_scenario("", "e.toml");
  apply_override(e, "solver.atol=2.5e-13");
  CHECK(e.model.solver.atol == doctest::Approx(2.5e-13));

  const Scenario before = s;
  std::string err = override_error(s, "cell.speed=-1");
  CHECK(err == "--set: cell.speed: -1 is out of range; allowed: > 0 um/min");
  CHECK(contains(override_error(s, "cell.sped=1"), "--set: cell.sped: unknown key (did you mean cell.speed?)"));
  CHECK(contains(override_error(s, "cell.speed=fast"), "--set: cell.speed: cannot parse"));
  CHECK(contains(override_error(s, "cell.particles=2.5"), "--set: cell.particles: expected an integer"));
  CHECK(contains(override_error(s, "cell.engine=front"), "--set: cell.engine: \"front\" is not a known value"));
  CHECK(contains(override_error(s, "cell.speed"), "--set: \"cell.speed\": expected section.key=value"));
  CHECK(contains(override_error(s, "cell=3"), "--set: cell: is a table"));
  CHECK(contains(override_error(s, "title=x"), "--set: title: unknown key (did you mean output.title?)"));
  CHECK(contains(override_error(s, "output.duration=0.01"), "--set: output.frame_interval"));
  // A failed override leaves the scenario unchanged.
  try {
    apply_override(s, "cell.speed=-1");
  } catch (const ScenarioError&) {
  }
  CHECK(s.model.cell.v_b == before.model.cell.v_b);
  CHECK(s.resolved_toml == before.resolved_toml);
}

TEST_CASE("scenario: several overrides are validated together") {
  Scenario s = parse_scenario("", "dir/s.toml");
  CHECK_THROWS_AS(apply_override(s, "init.kind=csv"), ScenarioError);
  apply_overrides(s, {"init.kind=csv", "init.file=pos.csv"});
  CHECK(s.init.kind == InitKind::Csv);
  CHECK(fs::path(s.init.file) == fs::absolute("dir/pos.csv").lexically_normal());
}

TEST_CASE("scenario: init.file is resolved relative to the scenario file") {
  const fs::path dir = fs::temp_directory_path() / "myxo_test_scenario";
  fs::create_directories(dir / "sub");
  {
    std::ofstream f(dir / "sub" / "s.toml");
    f << "[init]\nkind = \"h5md\"\nfile = \"../traj.h5\"\nframe = 3\n";
  }
  Scenario s = load_scenario((dir / "sub" / "s.toml").string());
  CHECK(s.init.kind == InitKind::H5md);
  CHECK(s.init.frame == 3);
  CHECK(fs::path(s.init.file) == (dir / "traj.h5").lexically_normal());
  // The record carries the resolved path, so it is valid from anywhere.
  CHECK(contains(s.resolved_toml, (dir / "traj.h5").lexically_normal().string()));
  Scenario again = parse_scenario(s.resolved_toml, "/elsewhere/r.toml");
  CHECK(again.init.file == s.init.file);
  // Absolute paths stay as they are.
  Scenario a = parse_scenario("[init]\nkind = \"csv\"\nfile = \"/data/x.csv\"\n", "q/a.toml");
  CHECK(a.init.file == "/data/x.csv");
  // An override resolves against the scenario file too.
  apply_override(s, "init.file=other.h5");
  CHECK(fs::path(s.init.file) == (dir / "sub" / "other.h5").lexically_normal());
  fs::remove_all(dir);
}

TEST_CASE("scenario: docs/SCENARIOS.md documents every key") {
  std::ifstream in(std::string(MYXO_SOURCE_DIR) + "/docs/SCENARIOS.md");
  REQUIRE(in);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string doc = buf.str();
  const auto keys = scenario_keys();
  CHECK(keys.size() > 30);
  for (const std::string& k : keys) {
    CAPTURE(k);
    CHECK(contains(doc, "`" + k + "`"));
  }
  // The key tables are the schema's, verbatim (regenerate with `myxo keys`).
  const std::string begin = "<!-- begin generated key tables: myxo keys -->\n", end = "<!-- end generated key tables -->";
  const auto b = doc.find(begin), e = doc.find(end);
  REQUIRE(b != std::string::npos);
  REQUIRE(e != std::string::npos);
  CHECK(doc.substr(b + begin.size(), e - b - begin.size()) == scenario_keys_markdown());
}

TEST_CASE("scenario: every force law's keys are in the schema, with their unit conversion and range") {
  const auto keys = scenario_keys();
  for (const ForceLaw* law : force_laws()) {
    CAPTURE(law->name());
    for (const auto& k : law->keys()) CHECK(std::find(keys.begin(), keys.end(), k.path) != keys.end());
  }
  CHECK(find_force_law("LateralRestriction") != nullptr);
  CHECK(find_force_law("NoSuchLaw") == nullptr);
  // A law's unit converts user units: 150 pN -> 1.5e-10 N; its range gives the error.
  CHECK(parse_scenario("[restriction]\ncritical_force = 150\n", "x.toml").model.restriction.F_c == 150 * 1e-12);
  CHECK(error_of("[restriction]\ncritical_angle = 181\n", "x.toml") ==
        "x.toml: restriction.critical_angle: 181 is out of range; allowed: > 0 and <= 180 degrees");
  CHECK(parse_scenario("[restriction]\ncritical_angle = 180\n", "x.toml").model.restriction.alpha_c == 180 * M_PI / 180);
  // B needs a cell that can bend (was an error naming no file or key).
  CHECK(error_of("[cell]\nparticles = 2\nbending = 1e-23\n", "x.toml") ==
        "x.toml: cell.bending: needs cell.particles >= 3 (a cell of 2 particles cannot bend); allowed: > 0 J*m "
        "(exactly one of cell.bending, cell.k_angular)");
}

TEST_CASE("scenario: contacts.bending_limiter is a switch of its own, defaulting to contacts.enabled (MODEL.md D25)") {
  auto terms = [](const std::string& toml) { return Model(parse_scenario(toml, "x.toml").model).term_names(); };
  auto has = [](const std::vector<std::string>& v, const char* name) {
    return std::find(v.begin(), v.end(), name) != v.end();
  };
  CHECK(has(terms(""), "BendingLimiter"));
  CHECK(has(terms(""), "SegmentContact"));
  CHECK_FALSE(has(terms("[contacts]\nenabled = false\n"), "BendingLimiter"));  // as before D25
  const auto kept = terms("[contacts]\nenabled = false\nbending_limiter = true\n");
  CHECK(has(kept, "BendingLimiter"));  // was silently removed
  CHECK_FALSE(has(kept, "SegmentContact"));
  CHECK_FALSE(has(terms("[contacts]\nbending_limiter = false\n"), "BendingLimiter"));
  CHECK_FALSE(has(terms("[model]\nrules = \"chapter3\"\n"), "BendingLimiter"));  // Chapter 3: no limiter (3.2)
}

TEST_CASE("scenario: contacts.parallel selects the contact rule for nearly parallel segments (MODEL.md D20)") {
  CHECK(parse_scenario("", "x.toml").model.parallel_contacts == ParallelContacts::Thesis);  // default: thesis 2.2
  CHECK(parse_scenario("[contacts]\nparallel = \"thesis\"\n", "x.toml").model.parallel_contacts ==
        ParallelContacts::Thesis);
  Scenario s = parse_scenario("[contacts]\nparallel = \"interval\"\n", "x.toml");
  CHECK(s.model.parallel_contacts == ParallelContacts::Interval);
  // The errors quoted in docs/SCENARIOS.md.
  CHECK(error_of("[contacts]\nparallel = \"middle\"\n", "x.toml") ==
        "x.toml: contacts.parallel: \"middle\" is not a known value; allowed: thesis, interval");
  CHECK(error_of("[contacts]\nparallel = true\n", "x.toml") ==
        "x.toml: contacts.parallel: expected a string, got boolean true; allowed: thesis, interval");
  CHECK(error_of("[contacts]\nparalel = \"interval\"\n", "x.toml") ==
        "x.toml: contacts.paralel: unknown key (did you mean contacts.parallel?); allowed: enabled, "
        "parallel, bending_limiter");
  CHECK(override_error(s, "contacts.parallel=middle") ==
        "--set: contacts.parallel: \"middle\" is not a known value; allowed: thesis, interval");
  apply_override(s, "contacts.parallel=thesis");
  CHECK(s.model.parallel_contacts == ParallelContacts::Thesis);
  // The resolved table keeps the choice.
  Scenario r = parse_scenario("[contacts]\nparallel = \"interval\"\n", "x.toml");
  CHECK(parse_scenario(r.resolved_toml, "x.toml").model.parallel_contacts == ParallelContacts::Interval);
}

TEST_CASE("scenario: shipped Chapter 3 scenarios state the Chapter 3 k^c (MODEL.md D26)") {
  int n = 0;
  for (const auto& e : fs::directory_iterator(shipped_dir())) {
    const std::string stem = e.path().stem().string();
    if (stem.rfind("movie-3.", 0) != 0) continue;
    CAPTURE(stem);
    const Scenario s = load_scenario(e.path().string());
    CHECK(s.model.rules == Rules::Chapter3);
    CHECK(s.model.cell.k_c == 6e-4);  // Table 2.1, as 3.2 says ("the same as in Chapter 2"), not 5.2's 0.01
    ++n;
  }
  CHECK(n >= 3);
}
