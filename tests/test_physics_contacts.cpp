// Segment-segment contacts (thesis 2.2 "Collision forces", Ericson's closest points) and
// the broad phase (NeighbourGrid): geometry, force law, periodic images, completeness, cost.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "myxo/forces.hpp"
#include "myxo/init.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/rng.hpp"
#include "myxo/segment.hpp"

using namespace myxo;

namespace {

const CellParams kCell;

Positions contact_forces(const Population& pop, double box, ParallelContacts rule = ParallelContacts::Thesis) {
  NeighbourGrid grid;
  grid.build(pop, pop.r, kCell.W, box);
  const SegmentContact sc(kCell.k_c, kCell.W, box, false, rule);
  Positions F = Positions::Zero(pop.r.rows(), 2);
  BodyAxes fr;
  const ForceContext ctx{pop, pop.r, fr, &grid};
  sc.add(ctx, 0, pop.cells(), F);
  return F;
}

// Two one-segment cells (N = 2): cell 0 is a1-b1, cell 1 is a2-b2.
Population two_segments(const Eigen::Vector2d& a1, const Eigen::Vector2d& b1, const Eigen::Vector2d& a2,
                        const Eigen::Vector2d& b2) {
  Population pop;
  pop.resize(2, 2);
  pop.r.row(0) = a1;
  pop.r.row(1) = b1;
  pop.r.row(2) = a2;
  pop.r.row(3) = b2;
  return pop;
}

// Exact point-segment distance, independent of the code under test.
double point_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double u = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + u * ab)).norm();
}
// Segment-segment distance by golden-section search over s (the distance is convex in s).
double segment_distance(const Eigen::Vector2d& a1, const Eigen::Vector2d& b1, const Eigen::Vector2d& a2,
                        const Eigen::Vector2d& b2) {
  double lo = 0, hi = 1;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 200; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (point_segment(a1 + m1 * (b1 - a1), a2, b2) < point_segment(a1 + m2 * (b1 - a1), a2, b2))
      hi = m2;
    else
      lo = m1;
  }
  const double s = 0.5 * (lo + hi);
  return std::min({point_segment(a1 + s * (b1 - a1), a2, b2), point_segment(a1, a2, b2), point_segment(b1, a2, b2),
                   point_segment(a2, a1, b1), point_segment(b2, a1, b1)});
}

// The minimum-image distance of segments s and q of pop.
double seg_dist(const Population& pop, int s, int q, double box) {
  const int spc = pop.N - 1, ps = (s / spc) * pop.N + s % spc, pq = (q / spc) * pop.N + q % spc;
  const Eigen::Vector2d a1 = pop.r.row(ps), b1 = pop.r.row(ps + 1);
  const Eigen::Vector2d sh = periodic_shift(a1, pop.r.row(pq).transpose(), box);
  return std::sqrt(closest_points(a1, b1, pop.r.row(pq).transpose() + sh, pop.r.row(pq + 1).transpose() + sh).dist2);
}

// Random bent cells scattered (with overlaps) over a square of side `side`.
Population scattered(int cells, double side, Rng& rng) {
  const int N = kCell.N;
  Population pop;
  pop.resize(cells, N);
  for (int c = 0; c < cells; ++c) {
    Eigen::Vector2d p(rng.uniform(0, side), rng.uniform(0, side));
    double th = rng.uniform(0, 2 * M_PI);
    for (int i = 0; i < N; ++i) {
      pop.r.row(c * N + i) = p;
      th += rng.uniform(-0.5, 0.5);
      p += kCell.l0() * Eigen::Vector2d(std::cos(th), std::sin(th));
    }
  }
  return pop;
}

}  // namespace

TEST_CASE("closest_points gives the true segment-segment distance (golden-section reference, 1e-9 relative)") {
  Rng rng(41);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector2d a1(rng.uniform(-1, 1), rng.uniform(-1, 1)), b1(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Eigen::Vector2d a2(rng.uniform(-1, 1), rng.uniform(-1, 1)), b2(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const ClosestPoints cp = closest_points(a1, b1, a2, b2);
    const double ref = segment_distance(a1, b1, a2, b2);
    CHECK(std::sqrt(cp.dist2) == doctest::Approx(ref).epsilon(1e-9).scale(1.0));
    CHECK(cp.s >= 0);
    CHECK(cp.s <= 1);
    CHECK(cp.t >= 0);
    CHECK(cp.t <= 1);
    CHECK((cp.d - ((a1 + cp.s * (b1 - a1)) - (a2 + cp.t * (b2 - a2)))).norm() <= 1e-15);
  }
}

TEST_CASE("SegmentContact: overlapping segments of two cells pushed apart along d/|d|, k^c (W-d) split (1-P), P") {
  const double W = kCell.W, kc = kCell.k_c, l0 = kCell.l0();
  Rng rng(42);
  int tested = 0;
  while (tested < 300) {
    const double th1 = rng.uniform(0, 2 * M_PI), th2 = rng.uniform(0, 2 * M_PI);
    const Eigen::Vector2d a1(rng.uniform(0, 1e-6), rng.uniform(0, 1e-6));
    const Eigen::Vector2d b1 = a1 + l0 * Eigen::Vector2d(std::cos(th1), std::sin(th1));
    const Eigen::Vector2d a2 = a1 + Eigen::Vector2d(rng.uniform(-0.8e-6, 0.8e-6), rng.uniform(-0.8e-6, 0.8e-6));
    const Eigen::Vector2d b2 = a2 + l0 * Eigen::Vector2d(std::cos(th2), std::sin(th2));
    const ClosestPoints cp = closest_points(a1, b1, a2, b2);
    const double d = std::sqrt(cp.dist2);
    if (!(d > 1e-3 * W && d < W)) continue;
    ++tested;
    const Population pop = two_segments(a1, b1, a2, b2);
    const Positions F = contact_forces(pop, 0.0);
    const Eigen::Vector2d f = kc * (W - d) * cp.d / d;  // on segment 1, away from segment 2
    const double tol = 1e-12 * f.norm();
    CHECK((Eigen::Vector2d(F.row(0)) - (1 - cp.s) * f).norm() <= tol);
    CHECK((Eigen::Vector2d(F.row(1)) - cp.s * f).norm() <= tol);
    CHECK((Eigen::Vector2d(F.row(2)) + (1 - cp.t) * f).norm() <= tol);
    CHECK((Eigen::Vector2d(F.row(3)) + cp.t * f).norm() <= tol);
    // equal and opposite: the pair force is computed once (canonical order); only the
    // (1-P), P split rounds, so the total is zero to a few ulps of |f|.
    CHECK(F.colwise().sum().norm() <= 4e-16 * f.norm());
    // pushed apart: a small move along the forces increases the distance
    const Positions moved = pop.r + (1e-3 * W / f.norm()) * F;
    CHECK(std::sqrt(closest_points(moved.row(0), moved.row(1), moved.row(2), moved.row(3)).dist2) > d);
  }
}

TEST_CASE("SegmentContact: parallel, endpoint, crossing, touching and separated segments") {
  const double W = kCell.W, kc = kCell.k_c, l0 = kCell.l0();
  SUBCASE("parallel overlap at distance 0.4 W") {
    const Population pop = two_segments({0, 0}, {l0, 0}, {0.3 * l0, 0.4 * W}, {1.3 * l0, 0.4 * W});
    const Positions F = contact_forces(pop, 0.0);
    const double mag = kc * 0.6 * W;
    CHECK((F.row(0) + F.row(1)).norm() == doctest::Approx(mag).epsilon(1e-12));
    CHECK((F.row(0) + F.row(1)).y() < 0);  // lower segment pushed down
    CHECK((F.row(2) + F.row(3)).y() == doctest::Approx(mag).epsilon(1e-12));
    CHECK(std::abs(F(0, 0)) + std::abs(F(1, 0)) + std::abs(F(2, 0)) + std::abs(F(3, 0)) <= 1e-12 * mag);  // along the normal only
  }
  SUBCASE("endpoint to endpoint: total bit-exactly zero") {
    const Population pop = two_segments({0, 0}, {l0, 0}, {-0.3 * W, 0.5 * W}, {-0.3 * W - l0, 0.5 * W + 0.2 * l0});
    const Positions F = contact_forces(pop, 0.0);
    CHECK(F.row(0).norm() == doctest::Approx(kc * (W - std::hypot(0.3 * W, 0.5 * W))).epsilon(1e-12));
    CHECK(F.row(1).norm() == 0.0);
    CHECK(F.row(3).norm() == 0.0);
    CHECK(F(0, 0) + F(2, 0) == 0.0);
    CHECK(F(0, 1) + F(2, 1) == 0.0);
  }
  SUBCASE("crossing segments (d = 0): pushed apart along the first segment's normal with k^c W") {
    const Population pop = two_segments({0, 0}, {l0, 0}, {0.5 * l0, -0.5 * l0}, {0.5 * l0, 0.5 * l0});
    const Positions F = contact_forces(pop, 0.0);
    CHECK((F.row(0) + F.row(1)).norm() == doctest::Approx(kc * W).epsilon(1e-12));
    CHECK(std::abs((F.row(0) + F.row(1)).x()) <= 1e-12 * kc * W);
    CHECK((F.colwise().sum()).norm() <= 4e-16 * kc * W);
  }
  SUBCASE("no force at d = W and beyond") {
    for (double gap : {1.0, 1.0 + 1e-9, 1.01, 2.0}) {
      CAPTURE(gap);
      const Population pop = two_segments({0, 0}, {l0, 0}, {0.2 * l0, gap * W}, {1.2 * l0, gap * W});
      CHECK(contact_forces(pop, 0.0).cwiseAbs().maxCoeff() == 0.0);
    }
    const Population just = two_segments({0, 0}, {l0, 0}, {0.2 * l0, 0.999 * W}, {1.2 * l0, 0.999 * W});
    CHECK(contact_forces(just, 0.0).cwiseAbs().maxCoeff() > 0.0);
  }
  SUBCASE("adjacent segments of one cell never touch; non-adjacent ones do") {
    Population bent;
    bent.resize(1, 3);  // hairpin at particle 1: segments 0 and 1 overlap but are adjacent
    bent.r.row(0) = Eigen::Vector2d(0, 0);
    bent.r.row(1) = Eigen::Vector2d(l0, 0);
    bent.r.row(2) = Eigen::Vector2d(0.1 * l0, 0.2 * W);
    CHECK(contact_forces(bent, 0.0).cwiseAbs().maxCoeff() == 0.0);
    Population fold;
    fold.resize(1, 4);  // U-turn: segments 0 and 2 are 0.4 W apart and interact
    fold.r.row(0) = Eigen::Vector2d(0, 0);
    fold.r.row(1) = Eigen::Vector2d(l0, 0);
    fold.r.row(2) = Eigen::Vector2d(l0, 0.4 * W);
    fold.r.row(3) = Eigen::Vector2d(0, 0.4 * W);
    const Positions F = contact_forces(fold, 0.0);
    CHECK(F.cwiseAbs().maxCoeff() > 0.0);
    CHECK((F.row(0) + F.row(1)).y() == doctest::Approx(-kc * 0.6 * W).epsilon(1e-12));
    CHECK(F.colwise().sum().norm() <= 4e-16 * kc * W);
  }
}

TEST_CASE("SegmentContact across the periodic boundary acts like the same contact in the middle of the box") {
  const double box = 20e-6, W = kCell.W;
  const int N = kCell.N;
  Rng rng(43);
  for (int trial = 0; trial < 40; ++trial) {
    // Two N=10 cells overlapping near the origin (one along a random axis, the other at
    // a small angle to it and offset by less than W sideways).
    Population base;
    base.resize(2, N);
    const double th = rng.uniform(0, 2 * M_PI), dth = rng.uniform(-0.5, 0.5), off = rng.uniform(0.2, 0.9) * W;
    const Eigen::Vector2d u(std::cos(th), std::sin(th)), n(-u.y(), u.x()), u2(std::cos(th + dth), std::sin(th + dth));
    const double sh = rng.uniform(-2e-6, 2e-6);
    for (int i = 0; i < N; ++i) {
      base.r.row(i) = (i - 4.5) * kCell.l0() * u;
      base.r.row(N + i) = off * n + (sh + (i - 4.5) * kCell.l0()) * u2;
    }
    const Positions Fref = [&] {
      Population mid = base;
      mid.r.rowwise() += Eigen::RowVector2d(0.5 * box, 0.5 * box);
      wrap_cells_into_box(mid, box);
      return contact_forces(mid, box);
    }();
    const double scale = Fref.cwiseAbs().maxCoeff();
    REQUIRE(scale > 0);
    for (const Eigen::RowVector2d& at : {Eigen::RowVector2d(0, 0.5 * box), Eigen::RowVector2d(0.5 * box, 0),
                                        Eigen::RowVector2d(0, 0), Eigen::RowVector2d(box, box)}) {
      Population edge = base;
      edge.r.rowwise() += at;
      wrap_cells_into_box(edge, box);
      const Positions F = contact_forces(edge, box);
      CAPTURE(trial);
      CHECK((F - Fref).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    }
  }
  // And one construction where the two cells certainly sit on opposite sides of x = 0.
  Population pop = two_segments({box - 0.2e-6, 5e-6}, {box - 0.2e-6 - kCell.l0(), 5e-6}, {0.1e-6, 5e-6 + 0.3 * W},
                                {0.1e-6 + kCell.l0(), 5e-6 + 0.3 * W});
  const Positions F = contact_forces(pop, box);
  // closest points: the two ends, 0.3 um apart in x and 0.3 W in y through the boundary
  const double d = std::hypot(0.3e-6, 0.3 * W);
  CHECK(F.row(0).norm() == doctest::Approx(kCell.k_c * (W - d)).epsilon(1e-9));
  // The neighbour's image sits at x = box + 0.1 um, right of the cell at x ~ box - 0.2 um:
  // that cell is pushed towards -x, the one at x ~ 0.1 um towards +x (not across the whole box).
  CHECK(F(0, 0) < 0);
  CHECK(F(2, 0) > 0);
}

TEST_CASE("NeighbourGrid finds every pair within W that brute force finds (200 cells, periodic and open)") {
  Rng rng(44);
  const double side = 30e-6;
  Population pop = scattered(200, side, rng);
  for (double box : {side, 0.0}) {
    CAPTURE(box);
    Population p = pop;
    wrap_cells_into_box(p, box);
    const int spc = p.N - 1, nseg = p.cells() * spc;
    std::set<std::pair<int, int>> brute, grid_pairs;
    for (int s = 0; s < nseg; ++s)
      for (int q = s + 1; q < nseg; ++q) {
        if (s / spc == q / spc && std::abs(s % spc - q % spc) < 2) continue;
        if (seg_dist(p, s, q, box) < kCell.W) brute.insert({s, q});
      }
    NeighbourGrid grid;
    grid.build(p, p.r, kCell.W, box);
    long duplicates = 0;
    for (int s = 0; s < nseg; ++s) {
      std::set<int> seen;
      grid.for_each_near(s, [&](int q) {
        duplicates += !seen.insert(q).second;
        if (q <= s || (s / spc == q / spc && std::abs(s % spc - q % spc) < 2)) return;
        if (seg_dist(p, s, q, box) < kCell.W) grid_pairs.insert({s, q});
      });
      CHECK(seen.count(s) == 1);
    }
    CHECK(duplicates == 0);  // a segment visited twice would get its contact force twice
    CHECK(brute.size() > 200);
    CHECK(grid_pairs == brute);
  }
}

TEST_CASE("NeighbourGrid cost is linear: candidate visits for 5000 vs 500 cells at equal density, ratio 10 +- 2") {
  const CellParams cell;
  auto visits = [&](int cells, double box, double grid_box) {
    Rng rng(45);
    const Population pop = init::random(cell, cells, box, false, rng);
    NeighbourGrid grid;
    grid.build(pop, pop.r, cell.W, grid_box);
    long n = 0;
    for (int s = 0; s < pop.cells() * (pop.N - 1); ++s) grid.for_each_near(s, [&](int) { ++n; });
    return static_cast<double>(n);
  };
  const double side_small = 100e-6, side_large = 100e-6 * std::sqrt(10.0);  // 5e6 cm^-2
  const double periodic = visits(5000, side_large, side_large) / visits(500, side_small, side_small);
  const double open = visits(5000, side_large, 0.0) / visits(500, side_small, 0.0);
  MESSAGE("visit ratio 5000/500 cells: periodic " << periodic << ", open " << open);
  CHECK(periodic == doctest::Approx(10).epsilon(0.2));
  CHECK(open == doctest::Approx(10).epsilon(0.2));
}

// ---- contacts.parallel = "interval" (docs/MODEL.md D20) ----

namespace {

// Segment 1 from the origin along +x (length l0); segment 2 of length l0 centred at (cx, h), at angle
// `angle` to segment 1 (reversed: pointing the other way).
Population pair_at(double cx, double h, double angle, bool reversed = false) {
  const double l0 = kCell.l0();
  const Eigen::Vector2d c(cx, h), u = (reversed ? -0.5 : 0.5) * l0 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  return two_segments({0, 0}, {l0, 0}, c - u, c + u);
}

// Largest change of any end force between two evaluations, over the largest end force.
double max_change(const Positions& a, const Positions& b) {
  return (a - b).rowwise().norm().maxCoeff() / std::max(a.rowwise().norm().maxCoeff(), b.rowwise().norm().maxCoeff());
}

// Net torque about the first particle, relative to |F| times the pair's extent.
double torque(const Population& pop, const Positions& F) {
  double tz = 0, scale = 0;
  for (int p = 0; p < pop.particles(); ++p) {
    const Eigen::Vector2d r = pop.r.row(p) - pop.r.row(0);
    tz += r.x() * F(p, 1) - r.y() * F(p, 0);
    scale = std::max(scale, r.norm() * F.row(p).norm());
  }
  return scale > 0 ? std::abs(tz) / scale : 0.0;
}

}  // namespace

TEST_CASE("contacts.parallel: turning a segment through parallel by 1e-6 rad moves the thesis force from end to end; "
          "the interval rule changes no end force by more than 1e-5 k^c W") {
  const double W = kCell.W, l0 = kCell.l0();
  // Expected for the interval rule: the force's magnitude moves by k^c dd <= k^c l0 1e-6 and its
  // direction turns by 1e-6 rad, so changes of ~1e-6 k^c W; the blend weight is ~3e-11 at 1e-6 rad.
  const double bound = 1e-5 * kCell.k_c * W;  // 3e-3 pN at k^c = 6e-4 N/m
  // Issue 4's example: segment 2 over the right part of segment 1 at 0.4 W.
  const Population plus = pair_at(0.8 * l0, 0.4 * W, 0.5e-6), minus = pair_at(0.8 * l0, 0.4 * W, -0.5e-6);
  const Positions tp = contact_forces(plus, 0.0), tm = contact_forces(minus, 0.0);
  const Positions ip = contact_forces(plus, 0.0, ParallelContacts::Interval),
                  im = contact_forces(minus, 0.0, ParallelContacts::Interval);
  MESSAGE("segment 1 end forces (pN), thesis: (" << tm.row(0).norm() * 1e12 << ", " << tm.row(1).norm() * 1e12
                                                 << ") -> (" << tp.row(0).norm() * 1e12 << ", "
                                                 << tp.row(1).norm() * 1e12 << "); interval: ("
                                                 << im.row(0).norm() * 1e12 << ", " << im.row(1).norm() * 1e12
                                                 << ") -> (" << ip.row(0).norm() * 1e12 << ", "
                                                 << ip.row(1).norm() * 1e12 << ")");
  CHECK(max_change(tp, tm) > 0.3);  // the thesis rule jumps: the test can fail
  CHECK((ip - im).rowwise().norm().maxCoeff() <= bound);
  // Parallel: the interval's middle. Segment 2 covers x in [0.3, 1.3] l0, the overlap is [0.3, 1] l0
  // on segment 1 (middle 0.65) and [0, 0.7] on segment 2 (middle 0.35).
  const Positions ie = contact_forces(pair_at(0.8 * l0, 0.4 * W, 0.0), 0.0, ParallelContacts::Interval);
  const double mag = kCell.k_c * 0.6 * W;
  CHECK(ie(0, 1) == doctest::Approx(-0.35 * mag).epsilon(1e-9));
  CHECK(ie(1, 1) == doctest::Approx(-0.65 * mag).epsilon(1e-9));
  CHECK(ie(2, 1) == doctest::Approx(0.65 * mag).epsilon(1e-9));
  CHECK(ie(3, 1) == doctest::Approx(0.35 * mag).epsilon(1e-9));
  CHECK(ie.col(0).cwiseAbs().maxCoeff() <= 1e-12 * mag);

  // Many configurations: overlapping, end to end, crossing the segment's line, same and opposite
  // directions, turned through parallel about several angles.
  Rng rng(46);
  double worst_interval = 0, worst_thesis = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double cx = rng.uniform(-0.9, 1.9) * l0, h = rng.uniform(0.05, 0.98) * W;
    const bool reversed = trial % 2 == 1;
    const double theta = 0.5e-6;
    const Population a = pair_at(cx, h, theta, reversed), b = pair_at(cx, h, -theta, reversed);
    const Positions ta = contact_forces(a, 0.0), tb = contact_forces(b, 0.0);
    worst_thesis = std::max(worst_thesis, (ta - tb).rowwise().norm().maxCoeff());
    CAPTURE(cx / l0);
    CAPTURE(h / W);
    CAPTURE(reversed);
    const double ch = (contact_forces(a, 0.0, ParallelContacts::Interval) -
                       contact_forces(b, 0.0, ParallelContacts::Interval)).rowwise().norm().maxCoeff();
    CHECK(ch <= bound);
    worst_interval = std::max(worst_interval, ch);
  }
  const double kcW = kCell.k_c * W;
  MESSAGE("largest end-force change over 1e-6 rad through parallel, in k^c W: thesis " << worst_thesis / kcW
                                                                                      << ", interval "
                                                                                      << worst_interval / kcW);
  CHECK(worst_thesis > 0.3 * kcW);
}

TEST_CASE("contacts.parallel = interval: continuous over the whole blend, from -20 to 20 degrees") {
  const double W = kCell.W, l0 = kCell.l0();
  for (double cx : {0.5 * l0, 0.8 * l0, 1.4 * l0}) {
    CAPTURE(cx / l0);
    const double step = 1e-4;  // rad
    double worst_i = 0, worst_t = 0;
    Positions prev_i, prev_t;
    for (double a = -0.35; a <= 0.35; a += step) {
      const Population pop = pair_at(cx, 0.6 * W, a);
      const Positions fi = contact_forces(pop, 0.0, ParallelContacts::Interval), ft = contact_forces(pop, 0.0);
      if (prev_i.rows()) {
        worst_i = std::max(worst_i, (fi - prev_i).rowwise().norm().maxCoeff());
        worst_t = std::max(worst_t, (ft - prev_t).rowwise().norm().maxCoeff());
      }
      prev_i = fi;
      prev_t = ft;
    }
    // k^c (W - d) with d >= 0.6 W - l0/2 sin(20 deg): at most 0.57 k^c W. The blend weight's slope
    // is at most 1.5 / (10 degrees) = 8.6 per rad and moves the split by at most the whole force,
    // so a Lipschitz bound of 10 x that per rad (the thesis rule has no bound: it jumps).
    const double fmax = 0.57 * kCell.k_c * W;
    MESSAGE("largest end-force change per 1e-4 rad step: interval " << worst_i / fmax << ", thesis " << worst_t / fmax
                                                                   << " of k^c 0.57 W");
    CHECK(worst_i <= 10 * fmax * step);
    if (cx < l0) CHECK(worst_t > 0.2 * fmax);  // overlapping: the thesis rule jumps at parallel
  }
}

TEST_CASE("contacts.parallel = interval: equal and opposite, no net torque, pushes apart; thesis rule from 10 degrees") {
  const double W = kCell.W, l0 = kCell.l0(), kc = kCell.k_c;
  Rng rng(47);
  int tested = 0;
  while (tested < 400) {
    const double angle = rng.uniform(-0.25, 0.25);  // within and beyond the 10-degree blend
    const Population pop = pair_at(rng.uniform(-0.9, 1.9) * l0, rng.uniform(0.02, 0.98) * W, angle, tested % 2 == 1);
    const ClosestPoints cp = closest_points(pop.r.row(0), pop.r.row(1), pop.r.row(2), pop.r.row(3));
    const double d = std::sqrt(cp.dist2);
    if (!(d > 1e-3 * W && d < W)) continue;
    ++tested;
    CAPTURE(angle);
    const Positions F = contact_forces(pop, 0.0, ParallelContacts::Interval);
    const double f = kc * (W - d);
    CHECK((F.row(0) + F.row(1)).norm() == doctest::Approx(f).epsilon(1e-12));  // the thesis's magnitude
    CHECK(F.colwise().sum().norm() <= 4e-16 * f);                                  // equal and opposite
    CHECK(torque(pop, F) <= 1e-14);  // along the line of the points it acts at: central
    const Positions moved = pop.r + (1e-3 * W / f) * F;
    CHECK(std::sqrt(closest_points(moved.row(0), moved.row(1), moved.row(2), moved.row(3)).dist2) > d);
    if (std::abs(angle) >= kParallelBlendAngle) CHECK((F - contact_forces(pop, 0.0)).cwiseAbs().maxCoeff() == 0.0);
  }
  // Issue 4's check: at 30 degrees the two rules agree bit for bit, whatever the configuration.
  for (int trial = 0; trial < 200; ++trial) {
    const double sign = trial % 2 ? 1 : -1;
    const Population pop = pair_at(rng.uniform(-0.5, 1.5) * l0, rng.uniform(0.0, 0.98) * W, sign * M_PI / 6,
                                   trial % 4 >= 2);
    CHECK((contact_forces(pop, 0.0, ParallelContacts::Interval) - contact_forces(pop, 0.0)).cwiseAbs().maxCoeff() ==
          0.0);
  }
}

TEST_CASE("contacts.parallel = interval: swapping the segments' roles swaps the forces (symmetric rule)") {
  CHECK(kSinParallelBlendAngle == doctest::Approx(std::sin(kParallelBlendAngle)).epsilon(1e-15));
  // interval_contact itself, both orders: s <-> t, d -> -d (to rounding).
  Rng rng(48);
  const double l0 = kCell.l0(), W = kCell.W;
  for (int trial = 0; trial < 300; ++trial) {
    const Population pop = pair_at(rng.uniform(-1, 2) * l0, rng.uniform(0, W), rng.uniform(-0.2, 0.2), trial % 2);
    const Eigen::Vector2d a1 = pop.r.row(0), b1 = pop.r.row(1), a2 = pop.r.row(2), b2 = pop.r.row(3);
    const ContactPoints x = interval_contact(a1, b1, a2, b2, closest_points(a1, b1, a2, b2));
    const ContactPoints y = interval_contact(a2, b2, a1, b1, closest_points(a2, b2, a1, b1));
    CHECK(x.s == doctest::Approx(y.t).epsilon(1e-9).scale(1.0));
    CHECK(x.t == doctest::Approx(y.s).epsilon(1e-9).scale(1.0));
    CHECK((x.d + y.d).norm() <= 1e-9 * W);
    CHECK(x.s >= 0);
    CHECK(x.s <= 1);
    CHECK(x.t >= 0);
    CHECK(x.t <= 1);
  }
}

TEST_CASE("contacts.parallel = interval: a population's contact forces sum to zero; thesis default unchanged") {
  Rng rng(49);
  const double side = 30e-6;
  Population pop = scattered(200, side, rng);
  wrap_cells_into_box(pop, side);
  const Positions F = contact_forces(pop, side, ParallelContacts::Interval);
  const Positions T = contact_forces(pop, side);
  const double scale = F.cwiseAbs().maxCoeff();
  REQUIRE(scale > 0);
  CHECK(F.colwise().sum().norm() <= 1e-13 * scale);
  CHECK((F - T).cwiseAbs().maxCoeff() > 0);  // some contacts are within 10 degrees of parallel
  // The Model builds the term with the rule from ModelParams.
  ModelParams m;
  m.domain.side = side;
  m.parallel_contacts = ParallelContacts::Interval;
  Model model(m);
  Positions Fm;
  model.forces(pop, pop.r, Fm);
  ModelParams mt = m;
  mt.parallel_contacts = ParallelContacts::Thesis;
  Model thesis(mt);
  Positions Ft;
  thesis.forces(pop, pop.r, Ft);
  CHECK((Fm - Ft).cwiseAbs().maxCoeff() == doctest::Approx((F - T).cwiseAbs().maxCoeff()).epsilon(1e-9));
}

TEST_CASE("NeighbourGrid with a non-finite position (a run about to stop): no undefined behaviour, the rest found") {
  // Two touching cells and a third with a NaN particle, open and periodic.
  for (double box : {0.0, 20e-6}) {
    CAPTURE(box);
    Population pop = two_segments({1e-6, 1e-6}, {1e-6 + kCell.l0(), 1e-6}, {1e-6, 1e-6 + 0.5 * kCell.W},
                                  {1e-6 + kCell.l0(), 1e-6 + 0.5 * kCell.W});
    Population bad;
    bad.resize(3, 2);
    bad.r.topRows(4) = pop.r;
    bad.r.row(4) = Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0);
    bad.r.row(5) = Eigen::Vector2d(2e-6, 2e-6);
    NeighbourGrid grid;
    grid.build(bad, bad.r, kCell.W, box);
    std::set<int> near0;
    grid.for_each_candidate(0, [&](int q) { near0.insert(q); });
    CHECK(near0.count(1) == 1);
  }
}

TEST_CASE("D23: segments of one cell fewer than same_cell_gap apart never touch; the limiter reaches min(W, l0)") {
  const double W = kCell.W, l0_30 = (kCell.L - W) / 29;
  CHECK(same_cell_gap(W, kCell.l0()) == 2);    // the thesis's N = 10: l0 = W, adjacent segments only
  CHECK(same_cell_gap(W, l0_30) == 5);         // N = 30: 3 l0 = 0.47 um < W <= 4 l0
  CHECK(same_cell_gap(W, kCell.L - W) == 2);   // N = 2
  Population pop;
  pop.resize(1, 30);
  for (int i = 0; i < 30; ++i) pop.r.row(i) = Eigen::Vector2d(i * l0_30, 0);
  NeighbourGrid grid;
  grid.build(pop, pop.r, W, 0);
  BodyAxes fr;
  const ForceContext ctx{pop, pop.r, fr, &grid};
  auto force = [&](const ForceTerm& t) {
    Positions F = Positions::Zero(pop.r.rows(), 2);
    t.add(ctx, 0, 1, F);
    return F;
  };
  // A straight cell at rest: nothing with D23, a push along the cell with the N = 10 rules.
  CHECK(force(SegmentContact(kCell.k_c, W, 0, false, ParallelContacts::Thesis, same_cell_gap(W, l0_30))).norm() == 0);
  CHECK(force(SegmentContact(kCell.k_c, W, 0, false, ParallelContacts::Thesis, 2)).norm() > 1e-12);
  CHECK(limiter_reach(W, l0_30) == l0_30);
  CHECK(limiter_reach(W, kCell.l0()) == W);
  CHECK(force(BendingLimiter(kCell.k_c, limiter_reach(W, l0_30))).norm() == 0);
  CHECK(force(BendingLimiter(kCell.k_c, W)).norm() > 1e-12);
  // A hairpin: particles 15..29 come back 0.3 W above 0..14, so segment 28 lies over segment 0
  // and is pushed off it (particle 0 down, particle 29 up).
  for (int i = 15; i < 30; ++i) pop.r.row(i) = Eigen::Vector2d((29 - i) * l0_30, 0.3 * W);
  grid.build(pop, pop.r, W, 0);
  const Positions F = force(SegmentContact(kCell.k_c, W, 0, false, ParallelContacts::Thesis, same_cell_gap(W, l0_30)));
  CHECK(F(0, 1) < -1e-12);
  CHECK(F(29, 1) > 1e-12);
}
