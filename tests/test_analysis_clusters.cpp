// Clusters (thesis 4.2: segment separation < W/4, i.e. centre-line distance < 5W/4, periodic
// minimum image, polar angle <= pi/6), their mutual-best-Jaccard tracking and cluster stability.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <random>
#include <vector>

#include "myxo/analysis.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using namespace myxo::analysis;

using myxo::test::add_cell;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double um = 1e-6;


Frame periodic_frame(double box, int N = 10) {
  Frame f;
  f.N = N;
  f.periodic = true;
  f.box[0] = f.box[1] = box;
  f.width = 0.5 * um;
  return f;
}

Clusters make_clusters(const std::vector<int32_t>& label) {
  Clusters c;
  c.label = label;
  for (int32_t l : label) {
    if (l < 0) continue;
    if (l >= c.count) {
      c.count = l + 1;
      c.size.resize(static_cast<size_t>(c.count), 0);
    }
    ++c.size[static_cast<size_t>(l)];
  }
  return c;
}

// Labels from ranges: {first, last_inclusive, label}.
std::vector<int32_t> labels(int M, std::initializer_list<std::array<int, 3>> ranges) {
  std::vector<int32_t> l(static_cast<size_t>(M), -1);
  for (const auto& r : ranges)
    for (int c = r[0]; c <= r[1]; ++c) l[static_cast<size_t>(c)] = r[2];
  return l;
}

}  // namespace

TEST_CASE("segment distance") {
  const double a0[2] = {0, 0}, a1[2] = {1, 0};
  const double b0[2] = {0.5, -1}, b1[2] = {0.5, 1};  // crossing
  CHECK(segment_distance(a0, a1, b0, b1) == doctest::Approx(0.0));
  const double c0[2] = {2, 1}, c1[2] = {3, 1};
  CHECK(segment_distance(a0, a1, c0, c1) == doctest::Approx(std::sqrt(2.0)));
  const double d0[2] = {0.2, 0.3}, d1[2] = {0.8, 0.3};  // parallel, overlapping in x
  CHECK(segment_distance(a0, a1, d0, d1) == doctest::Approx(0.3));
}

TEST_CASE("clusters: side-by-side parallel cells 0.1 um apart form a cluster; 0.2 um apart do not") {
  Frame f = periodic_frame(40 * um);
  add_cell(f, 10 * um, 10 * um, 0.0);
  add_cell(f, 10.7 * um, 10.6 * um, 0.0);  // centre lines 0.6 um apart: surface gap 0.1 < W/4
  Clusters c = find_clusters(f);
  CHECK(c.count == 1);
  CHECK(c.max_size == 2);
  CHECK(c.label[0] == 0);
  CHECK(c.label[1] == 0);
  CHECK(c.clustered_fraction == doctest::Approx(1.0));

  Frame g = periodic_frame(40 * um);
  add_cell(g, 10 * um, 10 * um, 0.0);
  add_cell(g, 10 * um, 10.7 * um, 0.0);  // gap 0.2 um > W/4 = 0.125 um
  c = find_clusters(g);
  CHECK(c.count == 0);
  CHECK(c.max_size == 1);
  CHECK(c.label[0] == -1);
  CHECK(c.clustered_fraction == doctest::Approx(0.0));
}

TEST_CASE("clusters: perpendicular or antiparallel neighbours do not cluster, 25 degrees does") {
  Frame f = periodic_frame(40 * um);
  add_cell(f, 10 * um, 10 * um, 0.0);                     // along x, spans x 5.5..10
  add_cell(f, 8 * um, 10.6 * um, -kPi / 2);  // points -y at cell 0, leading end 0.6 um above it
  CHECK(find_clusters(f).count == 0);
  ClusterOptions any_angle;
  any_angle.max_angle = kPi;  // the same pair is close enough: only the angle separates them
  CHECK(find_clusters(f, any_angle).count == 1);

  Frame g = periodic_frame(40 * um);
  add_cell(g, 10 * um, 10 * um, 0.0);
  add_cell(g, 5.5 * um, 10.6 * um, kPi);  // same line, opposite direction: polar angle pi
  CHECK(find_clusters(g).count == 0);
  CHECK(find_clusters(g, any_angle).count == 1);

  Frame h = periodic_frame(40 * um);
  add_cell(h, 10 * um, 10 * um, 0.0);
  add_cell(h, 10 * um, 10.6 * um, -25 * kPi / 180);  // leading end 0.6 um above, 25 deg off
  CHECK(find_clusters(h).count == 1);
}

TEST_CASE("clusters: cells across the periodic boundary cluster") {
  const double box = 20 * um;
  // Across y: one just above y = 0, the other just below y = box.
  Frame f = periodic_frame(box);
  add_cell(f, 10 * um, 0.2 * um, 0.0);
  add_cell(f, 10 * um, box - 0.4 * um, 0.0);  // minimum-image centre-line distance 0.6 um
  CHECK(find_clusters(f).count == 1);
  CHECK(find_clusters_brute_force(f).count == 1);

  // Across x: cell 0 sticks out of the box on the left (particles continuous, to x = -3.5 um),
  // cell 1 lies near x = box, beside cell 0's periodic image.
  Frame g = periodic_frame(box);
  add_cell(g, 1 * um, 5 * um, 0.0);
  add_cell(g, 18.5 * um, 5.6 * um, 0.0);
  CHECK(find_clusters(g).count == 1);
  // ... and a cell far from both does not join.
  add_cell(g, 10 * um, 12 * um, 0.0);
  const Clusters c = find_clusters(g);
  CHECK(c.count == 1);
  CHECK(c.label[2] == -1);
}

TEST_CASE("clusters: the grid gives the brute-force components (dense random periodic and open)") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  for (bool periodic : {true, false}) {
    Frame f = periodic_frame(30 * um);
    f.periodic = periodic;
    for (int c = 0; c < 300; ++c) {
      // Bent cells with nearly aligned orientations so that many pairs pass the angle test.
      double x = U(rng) * 30 * um, y = U(rng) * 30 * um, a = 0.6 * (U(rng) - 0.5) + (U(rng) < 0.2 ? kPi : 0);
      for (int i = 0; i < f.N; ++i) {
        f.position.push_back(x);
        f.position.push_back(y);
        a += 0.2 * (U(rng) - 0.5);
        x -= 0.5 * um * std::cos(a);
        y -= 0.5 * um * std::sin(a);
      }
      f.direction.push_back(U(rng) < 0.5 ? 1 : -1);
    }
    for (Orientation def : {Orientation::PoleToPole, Orientation::LeadingSegment}) {
      ClusterOptions opt;
      opt.orientation = def;
      const Clusters a = find_clusters(f, opt), b = find_clusters_brute_force(f, opt);
      CHECK(a.count > 3);
      CHECK(a.count == b.count);
      CHECK(a.max_size == b.max_size);
      CHECK(a.label == b.label);
      CHECK(a.size == b.size);
    }
  }
}

TEST_CASE("tracking: split keeps the id on the larger part, merge keeps the larger parent's id") {
  const int M = 20;
  ClusterTracker t;
  // Frame 1: A = cells 0-6, B = cells 10-12.
  std::vector<int32_t> id = t.next(make_clusters(labels(M, {{0, 6, 0}, {10, 12, 1}})));
  CHECK(id[0] == 0);
  CHECK(id[6] == 0);
  CHECK(id[10] == 1);
  CHECK(id[7] == -1);
  // Frame 2: A splits into 0-4 (keeps 0) and 5-6 (new id 2); B unchanged.
  id = t.next(make_clusters(labels(M, {{0, 4, 0}, {5, 6, 1}, {10, 12, 2}})));
  CHECK(id[0] == 0);
  CHECK(id[4] == 0);
  CHECK(id[5] == 2);
  CHECK(id[6] == 2);
  CHECK(id[10] == 1);
  // Frame 3: they merge again; the merged cluster keeps the id of the larger parent (0).
  id = t.next(make_clusters(labels(M, {{0, 6, 0}, {10, 12, 1}})));
  for (int c = 0; c <= 6; ++c) CHECK(id[static_cast<size_t>(c)] == 0);
  CHECK(id[10] == 1);
  // Frame 4: the small part splits off again: it gets a new id (3); 2 is never reused.
  id = t.next(make_clusters(labels(M, {{0, 4, 0}, {5, 6, 1}, {10, 12, 2}})));
  CHECK(id[5] == 3);
  CHECK(id[0] == 0);
  // Frame 5: a brand-new cluster from single cells gets a new id; B dissolves.
  id = t.next(make_clusters(labels(M, {{0, 4, 0}, {5, 6, 1}, {15, 16, 2}})));
  CHECK(id[15] == 4);
  CHECK(id[10] == -1);
  CHECK(id[5] == 3);
  // Frame 6: B's cells cluster again: new id (5), not 1.
  id = t.next(make_clusters(labels(M, {{0, 4, 0}, {5, 6, 1}, {10, 12, 2}})));
  CHECK(id[10] == 5);
  CHECK(t.ids_issued() == 6);
}

TEST_CASE("tracking: a split into equal halves keeps the id on the half with the lowest cell") {
  ClusterTracker t;
  t.next(make_clusters(labels(10, {{0, 5, 0}})));
  const std::vector<int32_t> id = t.next(make_clusters(labels(10, {{0, 2, 0}, {3, 5, 1}})));
  CHECK(id[0] == 0);
  CHECK(id[3] == 1);
}

TEST_CASE("tracking from frames: cells that part and meet again form a new cluster") {
  auto frame = [](double gap) {
    Frame f = periodic_frame(40 * um);
    add_cell(f, 10 * um, 10 * um, 0.0);
    add_cell(f, 10 * um, 10.5 * um + gap, 0.0);
    return f;
  };
  ClusterTracker t;
  std::vector<int32_t> id = t.next(frame(0.1 * um));
  CHECK(id == std::vector<int32_t>{0, 0});
  id = t.next(frame(0.05 * um));
  CHECK(id == std::vector<int32_t>{0, 0});
  id = t.next(frame(1 * um));
  CHECK(id == std::vector<int32_t>{-1, -1});
  id = t.next(frame(0.1 * um));
  CHECK(id == std::vector<int32_t>{1, 1});
}

TEST_CASE("cluster stability: mean residence per clustered cell over the run") {
  // 4 frames; cell 0 in one cluster throughout (4), cell 1 in two clusters (2 + 2 -> 2),
  // cell 2 never clustered (excluded), cell 3 in and out of the same id (1 + 1 -> 1).
  const std::vector<std::vector<int32_t>> ids = {
      {0, 0, -1, 1}, {0, 0, -1, -1}, {0, 5, -1, 1}, {0, 5, -1, -1}};
  const Stability s = cluster_stability(ids);
  CHECK(s.cells_ever_clustered == 3);
  CHECK(s.residences == 1 + 2 + 2);
  CHECK(s.mean_residence_frames == doctest::Approx(7.0 / 3));
  CHECK(s.stability == doctest::Approx(7.0 / 12));
  // Nobody ever clustered: 0.
  CHECK(cluster_stability({{-1, -1}, {-1, -1}}).stability == 0.0);
  // Everybody in one cluster all the time: 1.
  CHECK(cluster_stability({{2, 2}, {2, 2}, {2, 2}}).stability == doctest::Approx(1.0));
}
