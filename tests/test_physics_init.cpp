// Initial configurations (thesis 2.3, 2.A, 4.2): no overlaps, inside the box, as specified.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <utility>

#include "myxo/forces.hpp"
#include "myxo/init.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/scenario.hpp"
#include "myxo/simulation.hpp"

using namespace myxo;

namespace {
void check_in_box(const Population& pop, double box, double L) {
  for (int c = 0; c < pop.cells(); ++c) {
    const int p0 = c * pop.N;
    CHECK(pop.r(p0, 0) >= 0);
    CHECK(pop.r(p0, 0) < box);
    CHECK(pop.r(p0, 1) >= 0);
    CHECK(pop.r(p0, 1) < box);
    for (int i = 0; i < pop.N; ++i)  // a cell is never cut: the rest is within one length
      CHECK((pop.r.row(p0 + i) - pop.r.row(p0)).norm() <= L);
  }
}
double max_contact_force(const Population& pop, const CellParams& cell, double box) {
  NeighbourGrid grid;
  grid.build(pop, pop.r, cell.W, box);
  const SegmentContact sc(cell.k_c, cell.W, box);
  Positions F = Positions::Zero(pop.r.rows(), 2);
  BodyAxes fr;
  sc.add(ForceContext{pop, pop.r, fr, &grid}, 0, pop.cells(), F);
  return F.rowwise().norm().maxCoeff();
}
}  // namespace

TEST_CASE("init::random at 5e6 cm^-2 (500 cells, 100 um): no overlap, inside the box, random orientations") {
  const CellParams cell;
  Rng rng(71);
  const Population pop = init::random(cell, 500, 100e-6, false, rng);
  CHECK(pop.cells() == 500);
  CHECK(init::min_separation(pop, 100e-6) >= cell.W * (1 - 1e-9));
  check_in_box(pop, 100e-6, cell.L);
  int plus = 0;
  for (int c = 0; c < 500; ++c) plus += pop.ke[c] > 0;
  CHECK(plus > 200);  // directions random (binomial(500, 1/2): 250 +- 11)
  CHECK(plus < 300);
  Rng rng2(72);
  const Population al = init::random(cell, 500, 100e-6, true, rng2);
  CHECK(init::min_separation(al, 100e-6) >= cell.W * (1 - 1e-9));
  for (int c = 0; c < 500; ++c) {
    const Eigen::Vector2d o = al.r.row(c * cell.N + cell.N - 1) - al.r.row(c * cell.N);
    CHECK(std::abs(o.x()) / o.norm() == doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("init::aligned_packed (490 cells in 35 um, 1000 in 50 um): no overlap, inside, |orientation.x| = 1") {
  const CellParams cell;
  for (auto [n, box] : {std::pair{490, 35e-6}, std::pair{1000, 50e-6}}) {
    CAPTURE(n);
    Rng rng(73);
    const Population pop = init::aligned_packed(cell, n, box, rng);
    CHECK(pop.cells() == n);
    CHECK(init::min_separation(pop, box) >= cell.W * (1 - 1e-9));
    check_in_box(pop, box, cell.L);
    for (int c = 0; c < n; ++c) {
      const Eigen::Vector2d o = pop.r.row(c * cell.N + cell.N - 1) - pop.r.row(c * cell.N);
      CHECK(std::abs(o.x()) / o.norm() == doctest::Approx(1.0).epsilon(1e-12));
    }
  }
  Rng rng(74);
  CHECK_THROWS_AS(init::aligned_packed(cell, 2000, 35e-6, rng), std::runtime_error);
}

TEST_CASE("init::straight: particle 0 leads at the origin, spacing l0, trailing particle offset by 1% of W") {
  const CellParams cell;
  for (double angle : {0.0, 0.7, -2.0}) {
    const Population pop = init::straight(cell, 0.01, angle);
    CHECK(pop.ke[0] == 1);
    CHECK(pop.lead(0) == 0);
    CHECK(pop.r.row(0).norm() == 0.0);
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), n(-u.y(), u.x());
    for (int i = 0; i + 1 < cell.N; ++i) {  // all but the trailing particle on the axis behind the lead
      CHECK(Eigen::Vector2d(pop.r.row(i)).dot(n) == doctest::Approx(0).scale(1e-6 * cell.W));
      CHECK(-Eigen::Vector2d(pop.r.row(i)).dot(u) == doctest::Approx(i * cell.l0()).epsilon(1e-12));
    }
    const Eigen::Vector2d last = pop.r.row(cell.N - 1);
    CHECK(last.dot(n) == doctest::Approx(0.01 * cell.W).epsilon(1e-9));
    CHECK(-last.dot(u) == doctest::Approx((cell.N - 1) * cell.l0()).epsilon(1e-12));
  }
}

TEST_CASE("init::two_random: both leading particles in the L x L square, no overlap") {
  const CellParams cell;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    Rng rng(seed);
    const Population pop = init::two_random(cell, cell.L, rng);
    REQUIRE(pop.cells() == 2);
    for (int c = 0; c < 2; ++c) {
      const Eigen::Vector2d lead = pop.r.row(pop.row(c, pop.lead(c)));
      CHECK(lead.x() >= 0);
      CHECK(lead.x() <= cell.L);
      CHECK(lead.y() >= 0);
      CHECK(lead.y() <= cell.L);
    }
    CHECK(init::min_separation(pop, 0.0) >= cell.W * (1 - 1e-9));
  }
}

TEST_CASE("first steps of a 500-cell random population: no blow-up (contact forces of a few pN at most)") {
  ModelParams m;  // 100 um periodic box: 5e6 cm^-2
  Rng rng(75);
  const Population pop0 = init::random(m.cell, 500, m.domain.side, false, rng);
  // Nothing overlaps at t = 0. (With Table 2.1, l0 = (L-W)/(N-1) = W exactly: segments i and
  // i+2 of a straight cell sit at distance W up to rounding, so a 1e-23 N residue is allowed.)
  CHECK(max_contact_force(pop0, m.cell, m.domain.side) < 1e-18);
  // total force at t = 0: the engine's F^e/N per particle and nothing else (springs at rest)
  Model model(m);
  Positions F;
  model.forces(pop0, pop0.r, F);
  CHECK(F.rowwise().norm().maxCoeff() == doctest::Approx(m.cell.F_e / m.cell.N).epsilon(1e-6));
  Simulation sim(m, pop0, 76, 1);
  sim.advance_to(1e-3);  // the very first step (initial step 1 ms)
  CHECK(sim.stats().accepted == 1);
  const double f1 = max_contact_force(sim.population(), m.cell, m.domain.side);
  sim.advance_to(1.0);
  const double f2 = max_contact_force(sim.population(), m.cell, m.domain.side);
  MESSAGE("max contact force after the first step " << f1 * 1e12 << " pN, after 1 s " << f2 * 1e12 << " pN");
  CHECK(f1 < 1e-12);  // the very first step: far below a pN
  // After 1 s, cells placed nearly touching collide head on (~20 pN measured): bounded by the
  // engine force of one cell, not a blow-up.
  CHECK(f2 < m.cell.F_e);
}

// D75: Movie 2.9's packed aligned start is exactly symmetric: straight cells in lanes along x,
// heading +x or -x, meeting head-on on one line, so the angular springs do not act on it. Whether
// and when rounding breaks that symmetry depends on the build (one build kept rigid and flexible
// cells within 2.6e-22 m over 20 s of dopri5, CI's 5.4e-10 m); init.jitter breaks it for sure.
TEST_CASE("init.jitter (D75): moves every particle by at most jitter; on the packed start B then matters") {
  const auto start = [](const std::string& movie, double jitter_um) {
    Scenario s = load_scenario(std::string(MYXO_SOURCE_DIR) + "/scenarios/movie-" + movie + ".toml");
    apply_overrides(s, {"init.cells=40", "reversal.enabled=false", "solver.integrator=dopri5",
                        "init.jitter=" + std::to_string(jitter_um)});
    return std::make_pair(s, initial_population(s, s.model));
  };
  const auto [s0, exact] = start("2.9", 0);
  const auto [s1, jittered] = start("2.9", 1e-4);
  const Eigen::ArrayXXd d = (jittered.r - exact.r).array().abs();
  CHECK(d.maxCoeff() <= 1e-10);
  CHECK(d.maxCoeff() > 0.5e-10);
  CHECK((d > 0).count() == d.size());
  CHECK((start("2.9", 1e-4).second.r.array() == jittered.r.array()).all());  // the same stream
  // 20 s of dopri5: rigid (2.9) and flexible (2.10) cells.
  const auto run = [](const std::pair<Scenario, Population>& sp) {
    Simulation sim(sp.first.model, sp.second, sp.first.seed, 1);
    sim.advance_to(20.0);
    return Positions(sim.population().r);
  };
  // The exact start: every cell lies on one line y = const, bit for bit (no bend to act on).
  for (int c = 0; c < exact.cells(); ++c)
    for (int i = 1; i < exact.N; ++i) CHECK(exact.r(c * exact.N + i, 1) == exact.r(c * exact.N, 1));
  const Positions rigid_j = run(start("2.9", 1e-4)), flexible_j = run(start("2.10", 1e-4));
  CHECK((rigid_j - flexible_j).cwiseAbs().maxCoeff() > 1e-7);
}
