// analyze_trajectory end to end: an H5MD file written by hand, read back, every output checked.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/analyze.hpp"
#include "support/test_support.hpp"
#include "myxo/h5md.hpp"

using namespace myxo;
using namespace myxo::analysis;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double um = 1e-6;
constexpr double v_b = 4 * um / 60;

// Scratch directory for this file's test cases.
struct Scratch : myxo::test::Scratch {
  Scratch() : myxo::test::Scratch("myxo_test_analysis_") {}
};

void add_cell(Frame& f, double x0, double y0, double angle) {
  // Wrapped the way the writer does it: the whole cell shifted so that particle 0 is in [0, box).
  const double xs = f.box[0] * std::floor(x0 / f.box[0]), ys = f.box[1] * std::floor(y0 / f.box[1]);
  for (int i = 0; i < f.N; ++i) {
    f.position.push_back(x0 - xs - i * 0.5 * um * std::cos(angle));
    f.position.push_back(y0 - ys - i * 0.5 * um * std::sin(angle));
  }
  f.direction.push_back(1);
}

// Cells 0, 1: side by side (gap 0.1 um), gliding +x at v_b through the periodic wrap;
// cell 2 (if three): alone, gliding -y. Frames every 30 s for 60 min, no velocities stored.
std::string write_trajectory(const std::string& path, int cells) {
  TrajectoryMeta m;
  m.cells = cells;
  m.N = 10;
  m.periodic = true;
  m.box[0] = m.box[1] = 20 * um;
  m.width = 0.5 * um;
  TrajectoryWriter w(path, m);
  for (int k = 0; k <= 120; ++k) {
    const double t = 30.0 * k;
    Frame f;
    f.time = t;
    f.N = m.N;
    f.periodic = true;
    f.box[0] = f.box[1] = m.box[0];
    f.width = m.width;
    add_cell(f, 5 * um + v_b * t, 5 * um, 0.0);
    add_cell(f, 5 * um + v_b * t, 5.6 * um, 0.0);
    if (cells == 3) add_cell(f, 12 * um, 15 * um - v_b * t, -kPi / 2);
    w.write(f, k);
  }
  w.close();
  return path;
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool is_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in && sig[1] == 'P' && sig[2] == 'N' && sig[3] == 'G';
}

}  // namespace

TEST_CASE("analyze_trajectory: means, skip of the first 20 min, CSV, JSON and PNGs") {
  Scratch tmp;
  const std::string h5 = write_trajectory(tmp("three.h5"), 3);
  AnalyzeOptions opt;
  opt.skip_s = 20 * 60;
  opt.out_dir = tmp("out");
  const AnalyzeSummary s = analyze_trajectory(h5, opt);
  CHECK(s.frames_total == 121);
  CHECK(s.frames_analysed == 81);
  CHECK(s.t_first_s == doctest::Approx(1200));
  CHECK(s.cells == 3);
  // Ordered pairs: (0,1) parallel, (0,2) and (1,2) perpendicular: (2 - 4) / 6.
  CHECK(s.mean_alignment == doctest::Approx(-1.0 / 3));
  CHECK_FALSE(s.speed_from_velocity);
  CHECK(s.speed_frames == 81);
  CHECK(s.mean_speed_over_vb == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(s.mean_max_cluster_size == doctest::Approx(2));
  CHECK(s.mean_clusters == doctest::Approx(1));
  CHECK(s.mean_clustered_fraction == doctest::Approx(2.0 / 3));
  CHECK(s.stability.stability == doctest::Approx(1.0));
  CHECK(s.stability.cells_ever_clustered == 2);
  CHECK(s.stability_minutes == doctest::Approx(81 * 0.5));
  CHECK(s.autocorrelation_done);
  CHECK_FALSE(s.decay.reached);
  CHECK_FALSE(s.two_cell);

  const auto ts = lines(opt.out_dir + "/timeseries.csv");
  REQUIRE(ts.size() == 82);
  CHECK(ts[0] == "time_min,alignment,mean_speed_over_vb,max_cluster_size,max_cluster_fraction,clusters,clustered_fraction,"
                 "rotating_aggregates,rotating_fraction");
  CHECK(s.rotation_frames == 0);  // the file has no velocities: no milling order (D77)
  CHECK(ts[1].rfind("20,", 0) == 0);
  const auto ac = lines(opt.out_dir + "/autocorrelation.csv");
  REQUIRE(ac.size() == 82);
  CHECK(ac[0] == "lag_min,orientation_autocorrelation");

  std::ifstream js(opt.out_dir + "/analysis.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  CHECK(j["frames_analysed"] == 81);
  CHECK(j["speed_source"] == "displacement");
  CHECK(j["mean_speed_over_vb"].get<double>() == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(j["cluster_stability"]["stability"].get<double>() == doctest::Approx(1.0));
  CHECK(j["autocorrelation"]["decay_time_min"].is_null());
  for (const char* png : {"alignment.png", "mean_speed_over_vb.png", "max_cluster_fraction.png", "clusters.png",
                          "clustered_fraction.png", "autocorrelation.png"})
    CHECK_MESSAGE(is_png(opt.out_dir + "/" + png), png);
}

TEST_CASE("analyze_trajectory: two cells gliding side by side: C_t2 = 1, no effective collision") {
  Scratch tmp;
  const std::string h5 = write_trajectory(tmp("two.h5"), 2);
  AnalyzeOptions opt;  // no out_dir: nothing written
  const AnalyzeSummary s = analyze_trajectory(h5, opt);
  REQUIRE(s.two_cell);
  CHECK(s.collision.C_t2 == doctest::Approx(1.0));
  CHECK(s.collision.C_initial == doctest::Approx(1.0));
  CHECK_FALSE(s.collision.effective);
  // Tracked ids for the renderer: one cluster, id 0, in every frame.
  const auto ids = tracked_cluster_ids(h5);
  REQUIRE(ids.size() == 121);
  for (const auto& f : ids) CHECK(f == std::vector<int32_t>{0, 0});
}

TEST_CASE("analyze_trajectory: clear errors for a missing gnuplot and an empty window") {
  Scratch tmp;
  const std::string h5 = write_trajectory(tmp("two.h5"), 2);
  AnalyzeOptions opt;
  opt.skip_s = 3 * 3600;  // past the last frame
  CHECK_THROWS_WITH_AS(analyze_trajectory(h5, opt), doctest::Contains("no frame at or after skip_s"), std::runtime_error);

  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", tmp.dir.c_str(), 1);
  AnalyzeOptions p;
  p.out_dir = tmp("plots");
  CHECK_THROWS_WITH_AS(analyze_trajectory(h5, p), doctest::Contains("gnuplot not found"), std::runtime_error);
  ::setenv("PATH", saved.c_str(), 1);
  p.plots = false;
  CHECK_NOTHROW(analyze_trajectory(h5, p));
  CHECK(fs::exists(tmp("plots/timeseries.csv")));
  CHECK_FALSE(fs::exists(tmp("plots/alignment.png")));
}

TEST_CASE("analyze_trajectory: a turning ring of 24 cells is one rotating aggregate; its rows, JSON and plot (D77)") {
  Scratch tmp;
  TrajectoryMeta m;
  m.cells = 27;
  m.N = 10;
  m.periodic = true;
  m.box[0] = m.box[1] = 100 * um;
  m.width = 0.5 * um;
  const std::string h5 = tmp("ring.h5");
  {
    TrajectoryWriter w(h5, m);
    for (int k = 0; k <= 2; ++k) {
      Frame f;
      f.time = 60.0 * k;
      f.N = m.N;
      f.periodic = true;
      f.box[0] = f.box[1] = m.box[0];
      f.width = m.width;
      // Radius 16 um: 24 cells of 4.5 um on chords of 4.18 um, each one's tail 0.55 um beside the
      // next one's head (< W + W/4) and turned 15 degrees (< 30), so thesis 4.2's clusters join
      // the whole ring; 3 loose cells.
      myxo::test::add_turning_ring(f, 24, 16 * um, 50 * um, 50 * um, 3, v_b / (16 * um));
      w.write(f, k);
    }
    w.close();
  }
  AnalyzeOptions opt;
  opt.out_dir = tmp("ring");
  const AnalyzeSummary s = analyze_trajectory(h5, opt);
  CHECK(s.rotation_frames == 3);
  CHECK(s.final_rotating_aggregates == 1);
  CHECK(s.final_rotating_fraction == doctest::Approx(24.0 / 27));
  CHECK(s.mean_rotating_fraction == doctest::Approx(24.0 / 27));
  const auto ts = lines(opt.out_dir + "/timeseries.csv");
  REQUIRE(ts.size() == 4);
  std::vector<std::string> row;
  std::stringstream ss(ts[1]);
  for (std::string c; std::getline(ss, c, ',');) row.push_back(c);
  REQUIRE(row.size() == 9);
  CHECK(row[7] == "1");                                              // rotating_aggregates
  CHECK(std::stod(row[8]) == doctest::Approx(24.0 / 27).epsilon(1e-9));  // rotating_fraction
  std::ifstream js(opt.out_dir + "/analysis.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  CHECK(j["rotating_aggregates"]["final_aggregates"] == 1);
  CHECK(j["rotating_aggregates"]["min_cells"] == 10);
  CHECK(j["rotating_aggregates"]["mean_rotating_fraction"].get<double>() == doctest::Approx(24.0 / 27));
  CHECK(is_png(opt.out_dir + "/rotating_fraction.png"));
}
