// Reliability of input (issue 15): scenario files and CSV initial configurations that are not
// regular files, too large, nested too deep for toml++, or without any key; limits on the run's
// size; CSV byte order marks and echoed values. (New file: test_scenario.cpp and test_io.cpp are
// past 500 lines already.)
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "myxo/csv_cells.hpp"
#include "myxo/scenario.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::contains;
using myxo::test::error_of;

namespace {

struct Scratch : myxo::test::Scratch {
  Scratch() : myxo::test::Scratch("myxo_test_input_") {}
};

std::string write(const Scratch& tmp, const std::string& name, const std::string& text) {
  const std::string p = tmp(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}


std::string repeated(const std::string& unit, int n, const std::string& sep) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? sep : "") + unit;
  return s;
}

}  // namespace

TEST_CASE("input: only regular files are read as scenarios") {
  Scratch tmp;
  for (const std::string& p : {std::string("/dev/zero"), std::string("/dev/urandom"), std::string("/dev/null")}) {
    CAPTURE(p);
    const std::string e = error_of([&] { load_scenario(p); });
    CHECK(e == p + ": is not a regular file (a device, FIFO or socket is not read)");
  }
  CHECK(error_of([&] { load_scenario(tmp.dir.string()); }) == tmp.dir.string() + ": is a directory, not a regular file");
  const std::string fifo = tmp("fifo.toml");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(contains(error_of([&] { load_scenario(fifo); }), fifo + ": is not a regular file"));
  const std::string big = write(tmp, "big.toml", "description = \"" + std::string(2 << 20, 'x') + "\"\n");
  CHECK(contains(error_of([&] { load_scenario(big); }), "big.toml: is 2097169 bytes; allowed: at most 1048576 bytes"));
}

TEST_CASE("input: a scenario file without any key is an error; parse_scenario(\"\") gives the defaults") {
  Scratch tmp;
  for (const std::string& text : {std::string(""), std::string("# nothing\n\n# at all\n"), std::string("[cell]\n[output]\n")}) {
    CAPTURE(text);
    const std::string p = write(tmp, "empty.toml", text);
    CHECK(error_of([&] { load_scenario(p); }) ==
          p + ": no keys: an empty scenario would run the 500-cell 4 h default; write at least one key");
  }
  CHECK(parse_scenario("", "<defaults>").init.cells == 500);
  CHECK(load_scenario(write(tmp, "one.toml", "[cell]\nspeed = 4\n")).model.cell.v_b > 0);
}

TEST_CASE("input: keys and brackets nested too deep for toml++ are refused before it parses") {
  const std::string deep_key = repeated("a", 50000, ".") + " = 1\n";
  CHECK(error_of([&] { parse_scenario("seed = 2\n" + deep_key, "d.toml"); }) ==
        "d.toml:2: more than 64 dots and brackets outside strings on one line; allowed: at most 64 (no scenario key "
        "is nested deeper than two)");
  CHECK(contains(error_of([&] { parse_scenario("[" + repeated("a", 50000, ".") + "]\n", "d.toml"); }), "d.toml:1: more than 64"));
  // Brackets opened over many lines: the depth counts across lines.
  CHECK(contains(error_of([&] { parse_scenario("x = " + repeated("[", 100, "\n"), "d.toml"); }),
                 "d.toml:65: brackets nested deeper than 64"));
  // Dots in strings and comments do not count; the deepest key of the schema is two.
  const std::string dots(500, '.');
  const Scenario s = parse_scenario("description = \"" + dots + "\" # " + dots + "\n\"cell\".speed = 4.5\n[output]\ntitle = '" +
                                        dots + "'\n",
                                    "ok.toml");
  CHECK(s.description == dots);
  // Overrides pass through the same scan.
  Scenario d = parse_scenario("", "x.toml");
  CHECK_NOTHROW(apply_override(d, "output.title=" + dots));
}

TEST_CASE("input: output.duration and the number of frames are bounded") {
  CHECK(contains(error_of([] { parse_scenario("[output]\nduration = 1e30\n", "x.toml"); }),
                 "x.toml: output.duration: 1e+30 is out of range; allowed: > 0 and <= 1000000 min"));
  CHECK(contains(error_of([] { parse_scenario("[output]\nduration = inf\n", "x.toml"); }), "output.duration"));
  CHECK(error_of([] { parse_scenario("[output]\nduration = 240\nframe_interval = 1e-9\n", "x.toml"); }) ==
        "x.toml: output.frame_interval: 1e-09 is out of range (2.4e+11 frames over output.duration = 240 min; at most "
        "1000000 frames); allowed: > 0 min (at most output.duration, at least output.duration / 1000000)");
  CHECK_NOTHROW(parse_scenario("[output]\nduration = 1000000\nframe_interval = 1\n", "x.toml"));
}

TEST_CASE("input: CSV initial configurations: regular files only, byte order mark, short echoes") {
  Scratch tmp;
  CHECK(error_of([] { read_cells_csv("/dev/zero"); }) == "/dev/zero: is not a regular file (a device, FIFO or socket is not read)");
  const std::string fifo = tmp("cells.csv");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(contains(error_of([&] { read_cells_csv(fifo); }), "is not a regular file"));
  const std::string rows = "0,0,1,1,1\n0,1,1.5,1,1\n";
  const CsvCells c = read_cells_csv(write(tmp, "bom.csv", "\xEF\xBB\xBF" "cell,particle,x_um,y_um,direction\n" + rows));
  CHECK(c.cells == 1);
  CHECK(c.N == 2);
  CHECK(c.line == std::vector<int>{2, 3});
  const std::string wide = write(tmp, "wide.csv", "cell,particle,x_um,y_um,direction\n0,0," + std::string(10000000, '7') + "x,1,1\n");
  const std::string e = error_of([&] { read_cells_csv(wide); });
  CHECK(e == wide + ":2: x_um must be a finite number, got '" + std::string(80, '7') + "...'");
}

TEST_CASE("input: every malformed CSV in tests/data/bad_csv is refused naming its file and line") {
  // The same files run through `myxo run` (exit 2) as tests/data/bad/csv-*.toml in the CTest cli.
  const struct {
    const char* file;
    int line;
    const char* problem;
  } cases[] = {
      {"header-missing", 1, "expected header 'cell,particle,x_um,y_um,direction', got '0,0,1,1,+1'"},
      {"header-wrong-order", 1, "expected header"},
      {"columns-4", 3, "expected 5 columns (cell,particle,x_um,y_um,direction), got 4"},
      {"x-nan", 2, "x_um must be a finite number, got 'nan'"},
      {"y-inf", 2, "y_um must be a finite number, got 'inf'"},
      {"x-text", 2, "x_um must be a finite number, got '1.5x'"},
      {"x-overflow", 3, "x_um must be a finite number, got '1e400'"},
      {"x-far", 2, "x_um 1e12 is out of range; allowed: |x_um| <= 1e9 (1 km)"},
      {"direction-zero", 2, "direction must be +1 or -1, got '0'"},
      {"direction-mixed", 3, "cell 0: direction -1 differs from +1 given on line 2"},
      {"cell-skipped", 4, "expected cell 1 (cells are numbered 0,1,2,... in order), got cell 2"},
      {"cell-negative", 2, "cell must be a non-negative integer, got '-1'"},
      {"particle-missing", 3, "cell 0: missing particle 1 (got particle 2"},
      {"particle-repeated", 4, "cell 0: particle 1 repeated or out of order"},
      {"inconsistent-N", 6, "cell 1 has more particles than cell 0 (N=2, inconsistent N)"},
      {"header-only", 2, "no particle rows after the header"},
      {"empty", 1, "empty file: expected header"},
      {"binary", 1, "expected header"},
  };
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(MYXO_SOURCE_DIR "/tests/data/bad_csv"))
    n += entry.path().extension() == ".csv";
  CHECK(n == static_cast<int>(std::size(cases)));  // a new file needs its row here
  for (const auto& c : cases) {
    const std::string p = std::string(MYXO_SOURCE_DIR "/tests/data/bad_csv/") + c.file + ".csv";
    CAPTURE(p);
    const std::string e = error_of([&] { read_cells_csv(p); });
    CHECK(contains(e, p + ":" + std::to_string(c.line) + ": " + c.problem));
    CHECK(e.find('\n') == std::string::npos);
  }
}

TEST_CASE("input: a derived parameter that fails is a scenario error naming the key (found by fuzz_scenario)") {
  // cell.bending is calibrated on the cell's geometry before the cross-key checks ran: a cell
  // wider than long threw a bare std::runtime_error("calibrate_bending: ...") and exited 1.
  const std::string e = error_of([] {
    try {
      parse_scenario("[cell]\nlength = 2\nwidth = 5.2\nparticles = 10\nbending = 1.2e-23\n", "fat.toml");
    } catch (const ScenarioError&) {
      throw;
    } catch (const std::exception& other) {
      throw std::logic_error(std::string("not a ScenarioError: ") + other.what());
    }
  });
  CHECK(e == "fat.toml: cell.length: 2 is out of range; allowed: > 0 um (more than cell.width)");
}
