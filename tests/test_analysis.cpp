// Analysis measures on hand-built frames: alignment C (thesis 2.2), orientation autocorrelation
// C^a and its decay time (2.2), speed from displacements across the periodic wrap (4.2), and the
// two-cell collision measures C_t2, pair C and the effective-collision filter (2.3, 3.2), and the
// milling order of rotating aggregates (5.3, D77).
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "myxo/analysis.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using namespace myxo::analysis;

using myxo::test::add_cell;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double um = 1e-6;


Frame empty_frame(int N = 10, double t = 0) {
  Frame f;
  f.N = N;
  f.time = t;
  return f;
}

// Brute-force C over ordered pairs, straight from the thesis formula.
double alignment_pairs(const Frame& f, Orientation def) {
  const int M = f.cells();
  double sum = 0;
  for (int j = 0; j < M; ++j)
    for (int k = 0; k < M; ++k) {
      if (j == k) continue;
      double ax, ay, bx, by;
      orientation(f, j, def, ax, ay);
      orientation(f, k, def, bx, by);
      const double c = ax * bx + ay * by;
      sum += 2 * c * c - 1;
    }
  return sum / (static_cast<double>(M) * (M - 1));
}

}  // namespace

TEST_CASE("alignment: 1 for parallel cells, -1 for two perpendicular cells") {
  Frame f = empty_frame();
  for (int c = 0; c < 20; ++c) add_cell(f, c * 2 * um, c * 0.7 * um, 0.3, c % 2 ? +1 : -1);
  // Mixed k^e with the particles laid out so every o_j points the same way or opposite: C is
  // nematic, so both give 1.
  CHECK(alignment(f) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(alignment(f, Orientation::LeadingSegment) == doctest::Approx(1.0).epsilon(1e-12));

  Frame g = empty_frame();
  add_cell(g, 0, 0, 0.2);
  add_cell(g, 10 * um, 0, 0.2 + kPi / 2);
  CHECK(alignment(g) == doctest::Approx(-1.0).epsilon(1e-12));
}

TEST_CASE("alignment: about 0 for 2000 random orientations") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  Frame f = empty_frame(4);
  for (int c = 0; c < 2000; ++c) add_cell(f, U(rng) * 100 * um, U(rng) * 100 * um, 2 * kPi * U(rng));
  CHECK(std::abs(alignment(f)) < 0.05);
}

TEST_CASE("alignment: O(M) nematic form equals the brute-force pair sum (50 random bent cells)") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  Frame f = empty_frame(10);
  for (int c = 0; c < 50; ++c) {
    // A bent (random walk) cell so that pole-to-pole and leading-segment orientations differ.
    double x = U(rng) * 50 * um, y = U(rng) * 50 * um, a = 2 * kPi * U(rng);
    for (int i = 0; i < f.N; ++i) {
      f.position.push_back(x);
      f.position.push_back(y);
      a += 0.3 * (U(rng) - 0.5);
      x += 0.5 * um * std::cos(a);
      y += 0.5 * um * std::sin(a);
    }
    f.direction.push_back(U(rng) < 0.5 ? 1 : -1);
  }
  for (Orientation def : {Orientation::PoleToPole, Orientation::LeadingSegment})
    CHECK(std::abs(alignment(f, def) - alignment_pairs(f, def)) < 1e-12);
  CHECK(std::abs(alignment(f, Orientation::PoleToPole) - alignment(f, Orientation::LeadingSegment)) > 1e-6);
}

TEST_CASE("orientation autocorrelation: 1 for a straight-moving cell, decay never reached") {
  std::vector<Frame> frames;
  const double v = 4 * um / 60, dt = 6;
  for (int k = 0; k < 50; ++k) {
    Frame f = empty_frame(10, k * dt);
    add_cell(f, 5 * um + v * k * dt * std::cos(0.4), 5 * um + v * k * dt * std::sin(0.4), 0.4);
    add_cell(f, 30 * um - v * k * dt, 20 * um, kPi, -1);
    frames.push_back(f);
  }
  const Autocorrelation a = orientation_autocorrelation(frames);
  REQUIRE(a.C.size() == 50);
  CHECK(a.dt == doctest::Approx(dt));
  for (double c : a.C) CHECK(c == doctest::Approx(1.0).epsilon(1e-12));
  const DecayTime d = decay_time(a);
  CHECK_FALSE(d.reached);
}

TEST_CASE("orientation autocorrelation: a rotating cell gives cos(2 omega dt) and the right decay time") {
  // Cell rotating rigidly at omega: o(t) = angle omega t, so every term is cos 2 omega dt.
  const double omega = 2 * kPi / 600;  // one turn per 10 min
  const double dt = 2;
  std::vector<Frame> frames;
  for (int k = 0; k < 200; ++k) {
    Frame f = empty_frame(10, 100 + k * dt);
    const double a = omega * k * dt;
    add_cell(f, 10 * um + 2.25 * um * std::cos(a), 10 * um + 2.25 * um * std::sin(a), a);
    frames.push_back(f);
  }
  const Autocorrelation ac = orientation_autocorrelation(frames);
  REQUIRE(ac.C.size() == 200);
  CHECK(ac.C[0] == doctest::Approx(1.0).epsilon(1e-12));
  for (size_t l = 0; l < ac.C.size(); ++l) CHECK(ac.C[l] == doctest::Approx(std::cos(2 * omega * l * dt)).epsilon(1e-9));
  CHECK(ac.C[40] < ac.C[10]);
  const DecayTime d = decay_time(ac);
  REQUIRE(d.reached);
  const double expect = std::acos(0.05) / (2 * omega);  // ~71.5 s
  CHECK(d.time == doctest::Approx(expect).epsilon(1e-3));

  // Streaming accumulator with a bounded lag agrees with the batch form.
  AutocorrelationAccumulator acc(Orientation::PoleToPole, 30);
  for (const Frame& f : frames) acc.add(f);
  const Autocorrelation b = acc.result();
  REQUIRE(b.C.size() == 31);
  for (size_t l = 0; l < b.C.size(); ++l) CHECK(b.C[l] == doctest::Approx(ac.C[l]).epsilon(1e-12));
}

TEST_CASE("orientation autocorrelation: normalised per lag by the number of t values") {
  // One cell: orientation 0 for frames 0..2, then perpendicular at frame 3.
  // Lag 1: terms (1, 1, -1) / 3 = 1/3; lag 2: (1, -1)/2 = 0; lag 3: -1/1.
  std::vector<Frame> frames;
  for (int k = 0; k < 4; ++k) {
    Frame f = empty_frame(3, k * 1.0);
    add_cell(f, 5 * um, 5 * um, k < 3 ? 0.0 : kPi / 2);
    frames.push_back(f);
  }
  const Autocorrelation a = orientation_autocorrelation(frames);
  REQUIRE(a.C.size() == 4);
  CHECK(a.C[0] == doctest::Approx(1.0));
  CHECK(a.C[1] == doctest::Approx(1.0 / 3));
  CHECK(a.C[2] == doctest::Approx(0.0));
  CHECK(a.C[3] == doctest::Approx(-1.0));
  // Decay below 0.05 between lag 1 (1/3) and lag 2 (0): 1 + (1/3 - 0.05)/(1/3).
  const DecayTime d = decay_time(a);
  REQUIRE(d.reached);
  CHECK(d.time == doctest::Approx(1 + (1.0 / 3 - 0.05) / (1.0 / 3)));
  // Unequal spacing is refused.
  frames[3].time = 3.5;
  CHECK_THROWS_AS(orientation_autocorrelation(frames), std::invalid_argument);
}

TEST_CASE("speed from displacements: correct across the periodic wrap") {
  const double box = 20 * um, v = 4 * um / 60, dt = 30;  // 2 um per frame
  auto frame_at = [&](double t) {
    Frame f = empty_frame(10, t);
    f.periodic = true;
    f.box[0] = f.box[1] = box;
    // Cell 0 moves +x, cell 1 moves -y, cell 2 moves diagonally at 2 v; positions wrapped as the
    // writer does: each cell shifted by box multiples so that particle 0 is inside [0, box).
    auto put = [&](double x0, double y0, double angle) {
      const double xs = box * std::floor(x0 / box), ys = box * std::floor(y0 / box);
      add_cell(f, x0 - xs, y0 - ys, angle);
    };
    put(19 * um + v * t, 5 * um, 0.0);
    put(10 * um, 0.5 * um - v * t, -kPi / 2);
    put(19.5 * um + 2 * v * t / std::sqrt(2.0), 19.5 * um + 2 * v * t / std::sqrt(2.0), kPi / 4);
    return f;
  };
  const Frame a = frame_at(0), b = frame_at(dt);
  // The wrap really happened: particle 0 of cell 0 jumped back by about a box.
  REQUIRE(b.position[0] < a.position[0]);
  const std::vector<double> s = cell_speeds_from_displacement(a, b);
  REQUIRE(s.size() == 3);
  CHECK(s[0] == doctest::Approx(v).epsilon(1e-9));
  CHECK(s[1] == doctest::Approx(v).epsilon(1e-9));
  CHECK(s[2] == doctest::Approx(2 * v).epsilon(1e-9));
  CHECK(mean_speed_from_displacement(a, b) / v == doctest::Approx(4.0 / 3).epsilon(1e-9));
}

TEST_CASE("two-cell collision: C_t2 = 1 when nothing collides; a turn makes it effective") {
  const double v = 4 * um / 60, T = 300;
  Frame a = empty_frame(10, 0), b = empty_frame(10, T);
  // Two cells far apart moving straight for 5 min.
  add_cell(a, 0, 0, 0.0);
  add_cell(a, 50 * um, 50 * um, 2.0);
  add_cell(b, v * T, 0, 0.0);
  add_cell(b, 50 * um + v * T * std::cos(2.0), 50 * um + v * T * std::sin(2.0), 2.0);
  CHECK(orientational_stability(a, b) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK_FALSE(effective_collision(a, b));
  TwoCellCollision r = two_cell_collision(a, b);
  CHECK(r.C_t2 == doctest::Approx(1.0));
  CHECK(r.C_initial == doctest::Approx(std::cos(4.0)));  // 2cos^2(2) - 1
  CHECK(r.C_final == doctest::Approx(r.C_initial));
  CHECK_FALSE(r.effective);

  // Cell 1 turned by 10 degrees, cell 0 by 4: effective (>= 5 deg for at least one cell).
  const double d10 = 10 * kPi / 180, d4 = 4 * kPi / 180;
  Frame c = empty_frame(10, T);
  add_cell(c, v * T, 0, d4);
  add_cell(c, 50 * um, 50 * um, 2.0 + d10);
  CHECK(max_turn_degrees(a, c) == doctest::Approx(10.0).epsilon(1e-9));
  CHECK(effective_collision(a, c));
  CHECK(orientational_stability(a, c) == doctest::Approx((std::cos(2 * d4) + std::cos(2 * d10)) / 2));
  // 6 degrees (just above the threshold) is effective too, 4.9 is not.
  Frame g = empty_frame(10, T);
  add_cell(g, v * T, 0, 6 * kPi / 180);
  add_cell(g, 50 * um, 50 * um, 2.0);
  CHECK(effective_collision(a, g));
  CHECK(two_cell_collision(a, g).effective);
  Frame h = empty_frame(10, T);
  add_cell(h, v * T, 0, 4.9 * kPi / 180);
  add_cell(h, 50 * um, 50 * um, 2.0);
  CHECK_FALSE(effective_collision(a, h));
  CHECK_FALSE(two_cell_collision(a, h).effective);
  // Both below 5 degrees: not effective.
  Frame e = empty_frame(10, T);
  add_cell(e, v * T, 0, d4);
  add_cell(e, 50 * um, 50 * um, 2.0 - d4);
  CHECK_FALSE(effective_collision(a, e));
}

namespace {

// 12 straight cells tangent to a circle of radius 10 um about (cx, cy), heading anticlockwise, and
// 3 loose cells far off; velocities: a rigid rotation at omega about the centre (rotate = true) or
// a translation, for every particle. Periodic frames keep each cell whole with particle 0 in
// [0, box), as the writer does.
Frame ring(double cx, double cy, bool rotate, double box = 0, double drift = 0) {
  Frame f = empty_frame(10);
  if (rotate)
    myxo::test::add_turning_ring(f, 12, 10 * um, cx, cy, 3, 0.01, drift, 0);
  else
    myxo::test::add_turning_ring(f, 12, 10 * um, cx, cy, 3, 0.0, 1e-7, 0.5e-7);
  if (box > 0) {
    f.periodic = true;
    f.box[0] = f.box[1] = box;
    for (int c = 0; c < f.cells(); ++c) {
      const double sx = box * std::floor(f.position[2 * c * 10] / box), sy = box * std::floor(f.position[2 * c * 10 + 1] / box);
      for (int i = 0; i < 10; ++i) {
        f.position[2 * (c * 10 + i)] -= sx;
        f.position[2 * (c * 10 + i) + 1] -= sy;
      }
    }
  }
  return f;
}

// The ring's 12 cells as cluster 0, the loose cells single: clusters by hand, not find_clusters.
Clusters ring_clusters() {
  Clusters cl;
  cl.label.assign(15, -1);
  for (int c = 0; c < 12; ++c) cl.label[c] = 0;
  cl.size = {12};
  cl.count = 1;
  return cl;
}

}  // namespace

TEST_CASE("milling order: 1 for a rigidly turning ring, 0 for a translated one, across the periodic wrap (D77)") {
  const Clusters cl = ring_clusters();
  CHECK(milling_order(ring(50 * um, 50 * um, true), cl).at(0) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(milling_order(ring(50 * um, 50 * um, false), cl).at(0) == doctest::Approx(0.0).scale(1).epsilon(1e-9));
  // The ring centred 1 um from a corner of a 100 um box: wrapped cells, the same order.
  const Frame wrapped = ring(1 * um, 1 * um, true, 100 * um);
  CHECK(milling_order(wrapped, cl).at(0) == doctest::Approx(1.0).epsilon(1e-9));
  Frame open = wrapped;  // the same wrapped numbers read without the periodic image: not a ring
  open.periodic = false;
  CHECK(milling_order(open, cl).at(0) < 0.9);  // 0.82: the split ring is not turning about one centre
  // Rotating aggregates: at least 10 cells and order 0.5 (the defaults).
  const Rotation r = find_rotating(ring(50 * um, 50 * um, true), cl);
  CHECK(r.aggregates == 1);
  CHECK(r.rotating_fraction == doctest::Approx(12.0 / 15));
  CHECK(find_rotating(ring(50 * um, 50 * um, false), cl).aggregates == 0);
  RotationOptions big;
  big.min_cells = 13;
  CHECK(find_rotating(ring(50 * um, 50 * um, true), cl, big).aggregates == 0);
  big.min_cells = 12;
  CHECK(find_rotating(ring(50 * um, 50 * um, true), cl, big).aggregates == 1);
  // A turning ring that also drifts at twice its rim speed (0.1 um/s): the order falls between
  // the two, and the 0.5 threshold decides.
  const Frame drifting = ring(50 * um, 50 * um, true, 0, 2e-7);
  const double order = milling_order(drifting, cl).at(0);
  CHECK(order > 0.2);
  CHECK(order < 0.8);
  RotationOptions at;
  at.min_order = order - 1e-9;
  CHECK(find_rotating(drifting, cl, at).aggregates == 1);
  at.min_order = order + 1e-9;
  CHECK(find_rotating(drifting, cl, at).aggregates == 0);
  Frame still = ring(50 * um, 50 * um, true);
  still.velocity.clear();
  CHECK_THROWS_AS(milling_order(still, cl), std::invalid_argument);
}

namespace {

// Appends `cells` straight cells tangent to the arc of radius R about (cx, cy) from angle 0 to
// `arc` (rad), heading anticlockwise, with velocities of a rigid rotation at omega about the
// centre; then `stream` straight cells in a row along +x from (x0, y0), translating at v along x.
void add_arc_and_stream(Frame& f, int cells, double R, double cx, double cy, double arc, double omega, int stream,
                        double x0, double y0, double v) {
  const double pi = 3.14159265358979323846;
  for (int c = 0; c < cells; ++c) {
    const double phi = arc * (c + 0.5) / cells;
    myxo::test::add_cell(f, cx + R * std::cos(phi), cy + R * std::sin(phi), phi + pi / 2);
    for (int i = 0; i < f.N; ++i) {
      const size_t p = f.position.size() - 2 * static_cast<size_t>(f.N - i);
      f.velocity.push_back(-omega * (f.position[p + 1] - cy));
      f.velocity.push_back(omega * (f.position[p] - cx));
    }
  }
  for (int c = 0; c < stream; ++c) {
    myxo::test::add_cell(f, x0 + (c + 1) * 5 * um, y0, 0.0);
    for (int i = 0; i < f.N; ++i) {
      f.velocity.push_back(v);
      f.velocity.push_back(0.0);
    }
  }
}

// All cells of f as one touching group, as a stream joining them would make them.
Clusters one_group(const Frame& f) {
  Clusters cl;
  cl.label.assign(static_cast<size_t>(f.cells()), 0);
  cl.size = {f.cells()};
  cl.count = 1;
  return cl;
}

}  // namespace

TEST_CASE("a cell's centre of rotation: exact for a rigid rotation, none for a straight path (D77)") {
  const Frame f = ring(50 * um, 50 * um, true);
  RotationOptions opt;
  for (int c = 0; c < 12; ++c) {
    double x[2];
    REQUIRE(rotation_centre(f, c, opt, x));
    CHECK(std::hypot(x[0] - 50 * um, x[1] - 50 * um) < 1e-12);
  }
  double x[2];
  CHECK_FALSE(rotation_centre(ring(50 * um, 50 * um, false), 0, opt, x));  // translation: parallel velocities
  CHECK_FALSE(rotation_centre(f, 12, opt, x));  // a loose cell turns about the centre 30 um away: beyond max_radius
  opt.max_radius = 9 * um;  // the ring's centre lies 10 um from its cells
  CHECK_FALSE(rotation_centre(f, 0, opt, x));
  // Across the periodic corner: the same centre, within the box of particle 0's image.
  const Frame wrapped = ring(1 * um, 1 * um, true, 100 * um);
  REQUIRE(rotation_centre(wrapped, 6, RotationOptions{}, x));
  const double dx = std::remainder(x[0] - 1 * um, 100 * um), dy = std::remainder(x[1] - 1 * um, 100 * um);
  CHECK(std::hypot(dx, dy) < 1e-12);
}

TEST_CASE("a stream joining two turning rings: split into two aggregates by their centres (D77)") {
  Frame f = empty_frame(10);
  myxo::test::add_turning_ring(f, 12, 10 * um, 30 * um, 50 * um, 0, 0.01);
  myxo::test::add_turning_ring(f, 12, 10 * um, 90 * um, 50 * um, 0, -0.01);  // turning the other way
  add_arc_and_stream(f, 0, 0, 0, 0, 0, 0, 8, 37 * um, 50 * um, 1e-7);      // x = 42..77 um, gliding
  const Clusters cl = one_group(f);
  REQUIRE(milling_order(f, cl).at(0) < 0.5);  // the whole group does not turn about its centroid
  const Rotation r = find_rotating(f, cl);
  CHECK(r.aggregates == 2);
  CHECK(r.split_aggregates == 2);
  CHECK(r.rotating_fraction == doctest::Approx(24.0 / 32));
  RotationOptions whole;
  whole.split = false;
  CHECK(find_rotating(f, cl, whole).aggregates == 0);  // what D77 measured before the split
  RotationOptions small;
  small.min_cells = 13;  // each ring holds 12
  CHECK(find_rotating(f, cl, small).aggregates == 0);
}

TEST_CASE("a curved stream turns about a point outside itself: not an aggregate (D77)") {
  // 14 cells along a third of a circle of radius 10 um, moving along it, and a straight stream.
  Frame f = empty_frame(10);
  add_arc_and_stream(f, 14, 10 * um, 50 * um, 50 * um, 2.0944, 0.01, 10, 60 * um, 40 * um, 1e-7);
  const Clusters cl = one_group(f);
  REQUIRE(milling_order(f, cl).at(0) < 0.5);
  CHECK(find_rotating(f, cl).aggregates == 0);
  // The same arc's cells alone turn about their centroid enough (milling >= 0.5): only the
  // offset of their common centre from the centroid rejects them.
  Clusters arc = one_group(f);
  for (int c = 14; c < f.cells(); ++c) arc.label[static_cast<size_t>(c)] = -1;
  arc.size = {14};
  REQUIRE(milling_order(f, arc).at(0) >= 0.5);
  RotationOptions loose;
  loose.max_offset = 100;
  const Rotation r = find_rotating(f, cl, loose);
  CHECK(r.aggregates == 1);
  CHECK(r.rotating_fraction == doctest::Approx(14.0 / 24));
}
