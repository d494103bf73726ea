// Chapter 3 model (thesis 3.2): lateral restriction, the tangent towards the particle in front
// (Fig 3.2) and the improved collision rules (Fig 3.3A, 3.3B); N = 2 rigid rods (Chapter 4).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "myxo/forces.hpp"
#include "myxo/init.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/params.hpp"
#include "myxo/population.hpp"
#include "myxo/scenario.hpp"
#include "myxo/segment.hpp"
#include "myxo/simulation.hpp"

using namespace myxo;

namespace {

constexpr double um = 1e-6;

// The Chapter 3 model of the brief: Chapter 3 rules, restriction on, open plane, no reversals.
ModelParams chapter3_params() {
  ModelParams m;
  m.rules = Rules::Chapter3;
  m.restriction.enabled = true;
  m.domain.periodic = false;
  m.reversal.enabled = false;
  m.solver.atol = 2.5e-13;  // thesis 3.2
  return m;
}

// Two straight cells (offset 0): a target gliding along +x with its leading particle at the
// origin, and a pusher gliding along -y whose leading pole starts `gap` above the target's axis
// at x = x_hit (its body extends towards +y).
Population target_and_pusher(const CellParams& cell, double x_hit, double gap) {
  const Population t = init::straight(cell, 0.0, 0.0);
  const Population p = init::straight(cell, 0.0, -M_PI / 2);
  Population pop;
  pop.resize(2, cell.N);
  for (int i = 0; i < cell.N; ++i) {
    pop.r.row(i) = t.r.row(i);
    pop.r.row(cell.N + i) = p.r.row(i) + Eigen::RowVector2d(x_hit, gap);
  }
  return pop;
}

struct PushResult {
  double max_lateral_middle = 0;  // max |dy| of the target's particles 4 and 5 (restricted part), m
  double max_lateral_tip = 0;     // max |dy| of the target's leading particle 0 (free tip), m
  bool middle_always_restricted = true;
  bool contact_seen = false;
};

// Runs the target/pusher pair for `duration` s and records the target's lateral (y) motion.
PushResult push(const ModelParams& m, double x_hit, double duration) {
  const Population pop0 = target_and_pusher(m.cell, x_hit, m.cell.W + 0.02 * um);
  Simulation sim(m, pop0, 1, 1);
  PushResult res;
  auto record = [&](double) {
    const Population& p = sim.population();
    for (int i : {4, 5}) res.max_lateral_middle = std::max(res.max_lateral_middle, std::abs(p.r(i, 1) - pop0.r(i, 1)));
    res.max_lateral_tip = std::max(res.max_lateral_tip, std::abs(p.r(0, 1) - pop0.r(0, 1)));
    if (m.restriction.enabled)
      for (int i = 3; i < m.cell.N; ++i) res.middle_always_restricted &= p.restricted[i] == 1;
    // The pusher's leading pole reached contact distance of the target's axis.
    if (p.r(m.cell.N, 1) - p.r(0, 1) < m.cell.W) res.contact_seen = true;
  };
  sim.advance_to(duration, record);
  return res;
}

// Smallest distance between a segment of cell 0 and a segment of cell 1 (open plane), m.
double intercell_distance(const Population& pop) {
  const int N = pop.N;
  double best = 1e300;
  for (int i = 0; i + 1 < N; ++i)
    for (int j = 0; j + 1 < N; ++j) {
      const ClosestPoints cp = closest_points(pop.r.row(i).transpose(), pop.r.row(i + 1).transpose(),
                                              pop.r.row(N + j).transpose(), pop.r.row(N + j + 1).transpose());
      best = std::min(best, std::sqrt(cp.dist2));
    }
  return best;
}

Positions contact_forces(const Population& pop, bool chapter3) {
  const CellParams cell;
  NeighbourGrid grid;
  grid.build(pop, pop.r, cell.W, 0.0);
  const SegmentContact sc(cell.k_c, cell.W, 0.0, chapter3);
  Positions F = Positions::Zero(pop.r.rows(), 2);
  BodyAxes fr;
  const ForceContext ctx{pop, pop.r, fr, &grid};
  sc.add(ctx, 0, pop.cells(), F);
  return F;
}

// Two cells of three particles each (two segments), positions in um.
Population two_three_particle_cells(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  Population pop;
  pop.resize(2, 3);
  for (int i = 0; i < 3; ++i) {
    pop.r.row(i) = a[i].transpose() * um;
    pop.r.row(3 + i) = b[i].transpose() * um;
  }
  return pop;
}

Eigen::Vector2d cell_total(const Positions& F, int cell, int N) {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (int i = 0; i < N; ++i) s += F.row(cell * N + i).transpose();
  return s;
}

}  // namespace

TEST_CASE("chapter3: lateral restriction stops a laterally pushed cell's restricted part") {
  // The pusher's pole hits the target between particles 4 and 5 (restricted: N_f = 3 free
  // particles 0..2 at the leading pole). The contact force is bounded by the pusher's engine
  // force (100 pN) < F_c = 200 pN, so the middle stays restricted (checked at every step).
  // Tolerance: the restricted middle moves laterally at least 100x less than unrestricted
  // (the drag ratio 1e6 / 2 predicts ~5e5x); the unrestricted push must be a real one (>= 0.1 um).
  ModelParams restricted = chapter3_params();
  ModelParams free = restricted;
  free.restriction.enabled = false;
  const double x_hit = -2.25 * um, duration = 20.0;
  const PushResult r = push(restricted, x_hit, duration);
  const PushResult f = push(free, x_hit, duration);
  CAPTURE(r.max_lateral_middle);
  CAPTURE(f.max_lateral_middle);
  CHECK(r.contact_seen);
  CHECK(f.contact_seen);
  CHECK(r.middle_always_restricted);
  CHECK(f.max_lateral_middle > 0.1 * um);
  CHECK(r.max_lateral_middle * 100 < f.max_lateral_middle);
  MESSAGE("push at the middle: restricted " << r.max_lateral_middle << " m, unrestricted " << f.max_lateral_middle << " m");
}

TEST_CASE("chapter3: lateral restriction leaves the free tip free") {
  // The pusher's pole hits the target's free tip (between particles 0 and 1). The tip is free,
  // so it must move laterally comparably to the unrestricted case; the restricted particle 3 acts
  // as a pivot held by the angular springs. Tolerance: restricted tip >= 1/4 of the unrestricted
  // tip (measured about 0.57 with the default k^a = 1e-15 N*m: "comparable"; a restricted tip,
  // drag ratio 1e6, would give ~1e-5). The middle is not compared here: with the Chapter 3
  // tangent it follows the path the deflected tip lays down, so it moves a little laterally.
  ModelParams restricted = chapter3_params();
  ModelParams free = restricted;
  free.restriction.enabled = false;
  const double x_hit = -0.25 * um, duration = 8.0;
  const PushResult r = push(restricted, x_hit, duration);
  const PushResult f = push(free, x_hit, duration);
  CAPTURE(r.max_lateral_tip);
  CAPTURE(f.max_lateral_tip);
  CAPTURE(r.max_lateral_middle);
  CHECK(r.contact_seen);
  CHECK(f.max_lateral_tip > 0.1 * um);
  CHECK(r.max_lateral_tip > 0.25 * f.max_lateral_tip);
}

TEST_CASE("chapter3: a released particle is restricted again once the release condition ends") {
  // Tiny F_c (0.5 pN): the contact releases the particles it pushes. The pusher hits the
  // target near its trailing pole; the target glides on (+x) and leaves the pusher behind.
  // After separation every particle outside the free tip must be restricted again (exact flags).
  ModelParams m = chapter3_params();
  m.restriction.F_c = 0.5e-12;
  const Population pop0 = target_and_pusher(m.cell, -4.4 * um, m.cell.W + 0.02 * um);
  Simulation sim(m, pop0, 1, 1);
  bool released = false;
  sim.advance_to(30.0, [&](double) {
    const Population& p = sim.population();
    for (int i = 3; i < m.cell.N; ++i) released |= p.restricted[i] == 0;
  });
  CHECK(released);
  sim.advance_to(90.0);
  const Population& p = sim.population();
  CHECK(intercell_distance(p) > m.cell.W);  // the cells have separated
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < m.cell.N; ++i) {
      const int from_lead = p.ke[c] > 0 ? i : m.cell.N - 1 - i;
      CAPTURE(c);
      CAPTURE(i);
      CHECK(p.restricted[c * m.cell.N + i] == (from_lead >= m.restriction.free_tip ? 1 : 0));
    }
}

TEST_CASE("chapter3: Fig 3.3A, an end touching two adjacent segments at their shared endpoint is one contact") {
  // Cell B is a ^ with its vertex (shared endpoint of segments b and c) at the origin; cell A's
  // pole sits 0.3 um above it. Chapter 2 counts the contact with b and with c (doubled);
  // Chapter 3 once. Tolerance: 1e-9 relative.
  const Population pop = two_three_particle_cells({{0, 0.3}, {0, 0.8}, {0, 1.3}}, {{-1, -0.5}, {0, 0}, {1, -0.5}});
  const CellParams cell;
  const Eigen::Vector2d f2 = cell_total(contact_forces(pop, false), 0, 3);
  const Eigen::Vector2d f3 = cell_total(contact_forces(pop, true), 0, 3);
  const double one = cell.k_c * (cell.W - 0.3 * um);  // k^c (W - d), along +y
  CAPTURE(f2.transpose());
  CAPTURE(f3.transpose());
  CHECK((f3 - 0.5 * f2).norm() <= 1e-9 * f2.norm());
  CHECK(std::abs(f3.y() - one) <= 1e-9 * one);
  CHECK(std::abs(f3.x()) <= 1e-9 * one);
  // Newton's third law holds under both rules.
  CHECK((cell_total(contact_forces(pop, true), 1, 3) + f3).norm() <= 1e-9 * one);
}

TEST_CASE("chapter3: Fig 3.3B, no end-to-end friction next to a lateral contact") {
  // Cell B lies along x: segment b = (-1,0)-(0,0), c = (0,0)-(1,0). Cell A's pole at (0.1, 0.3)
  // touches b's end (0,0) end-to-end and c's interior laterally. Chapter 2: the end-to-end force
  // has an x (tangential, friction-like) component. Chapter 3: only the lateral contact, so the
  // force on A is normal to c. Tolerance: |F.x| <= 1e-9 |F|.
  const Population pop = two_three_particle_cells({{0.1, 0.3}, {0.1, 0.8}, {0.1, 1.3}}, {{-1, 0}, {0, 0}, {1, 0}});
  const CellParams cell;
  const Eigen::Vector2d f2 = cell_total(contact_forces(pop, false), 0, 3);
  const Eigen::Vector2d f3 = cell_total(contact_forces(pop, true), 0, 3);
  CAPTURE(f2.transpose());
  CAPTURE(f3.transpose());
  REQUIRE(f3.norm() > 0);
  CHECK(std::abs(f2.x()) > 0.01 * f2.norm());  // the Chapter 2 friction the rule removes
  CHECK(std::abs(f3.x()) <= 1e-9 * f3.norm());
  CHECK(std::abs(f3.y() - cell.k_c * (cell.W - 0.3 * um)) <= 1e-9 * f3.norm());
}

TEST_CASE("chapter3: an N = 2 rigid rod glides at v_b") {
  // Chapter 4's "perfectly rigid rods" with Chapter 3 rules (restriction on: N_f = 3 > N, all
  // free). Tolerance: 1%.
  ModelParams m = chapter3_params();
  m.cell.N = 2;
  for (double angle : {0.0, 0.7, -2.0}) {
    CAPTURE(angle);
    const Population pop0 = init::straight(m.cell, 0.0, angle);
    Simulation sim(m, pop0, 1, 1);
    const double T = 60.0;
    sim.advance_to(T);
    const Population& p = sim.population();
    for (int i = 0; i < 2; ++i) {
      const double v = std::hypot(p.r(i, 0) - pop0.r(i, 0), p.r(i, 1) - pop0.r(i, 1)) / T;
      CAPTURE(v);
      CHECK(std::abs(v - m.cell.v_b) <= 0.01 * m.cell.v_b);  // explicit: doctest::Approx has scale 1, useless in SI
    }
    // Rigid: the rod keeps its length l0 = L - W within 1%.
    const double len = std::hypot(p.r(1, 0) - p.r(0, 0), p.r(1, 1) - p.r(0, 1));
    CHECK(std::abs(len - m.cell.l0()) <= 0.01 * m.cell.l0());
  }
}

TEST_CASE("chapter3: the tangent points to the particle in front (Fig 3.2)") {
  // A bent cell on an irregular arc. k^e = +1: the particle in front of i is i - 1; k^e = -1:
  // i + 1. The leading particle has none: its tangent is -k^e l along its segment (3.2).
  // Tolerance: |t x u| <= 1e-12 and t.u > 0 with u the unit vector to the particle in front.
  const int N = 10;
  Population pop;
  pop.resize(1, N);
  for (int i = 0; i < N; ++i) {
    const double th = 0.25 * i + 0.05 * std::sin(3.0 * i);
    pop.r.row(i) = Eigen::RowVector2d(std::cos(th), std::sin(th)) * (3 * um);
  }
  for (int ke : {1, -1}) {
    CAPTURE(ke);
    pop.ke[0] = ke;
    BodyAxes fr3, fr2;
    fr3.t.resize(N, 2);
    fr3.n.resize(N, 2);
    fr2.t.resize(N, 2);
    fr2.n.resize(N, 2);
    compute_body_axes(pop, pop.r, 0, 1, fr3, Rules::Chapter3);
    compute_body_axes(pop, pop.r, 0, 1, fr2, Rules::Chapter2);
    double ch2_worst = 0;
    for (int i = 0; i < N; ++i) {
      CAPTURE(i);
      const int front = i - ke;
      Eigen::Vector2d u;
      if (front >= 0 && front < N)
        u = (pop.r.row(front) - pop.r.row(i)).transpose().normalized();
      else  // the leading particle: away from the particle behind it
        u = (pop.r.row(i) - pop.r.row(i + ke)).transpose().normalized();
      const Eigen::Vector2d t = fr3.t.row(i).transpose(), n = fr3.n.row(i).transpose();
      CHECK(std::abs(t.x() * u.y() - t.y() * u.x()) <= 1e-12);
      CHECK(t.dot(u) > 0);
      CHECK(std::abs(t.norm() - 1) <= 1e-12);
      CHECK(std::abs(n.dot(t)) <= 1e-12);  // n is t rotated by pi/2
      CHECK(t.x() * n.y() - t.y() * n.x() == doctest::Approx(1.0));
      const Eigen::Vector2d t2 = fr2.t.row(i).transpose();
      ch2_worst = std::max(ch2_worst, std::abs(t2.x() * u.y() - t2.y() * u.x()));
    }
    CHECK(ch2_worst > 0.05);  // the Chapter 2 average tangent differs on a bent cell
  }
}

// restriction.free_tip is only range-checked when restriction is enabled: an N = 2 rod
// (thesis Chapter 4, Movies 4.10-4.16) without restriction needs no free_tip.
TEST_CASE("chapter3: an N = 2 scenario with restriction off needs no free_tip") {
  CHECK_NOTHROW(parse_scenario("[cell]\nparticles = 2\nk_angular = 1e-15\n", "n2.toml"));
  CHECK_THROWS_WITH_AS(
      parse_scenario("[cell]\nparticles = 2\nk_angular = 1e-15\n[restriction]\nenabled = true\n", "n2r.toml"),
      doctest::Contains("restriction.free_tip"), ScenarioError);
}
