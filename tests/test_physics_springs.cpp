// Internal force laws of thesis 2.2: linear springs, angular springs, the Chapter 2
// bending limiter, and momentum conservation of all internal forces (springs + contacts).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "myxo/forces.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/rng.hpp"
#include "myxo/segment.hpp"

using namespace myxo;

namespace {

Population chain(const std::vector<Eigen::Vector2d>& pts) {
  Population pop;
  pop.resize(1, static_cast<int>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) pop.r.row(static_cast<Eigen::Index>(i)) = pts[i];
  return pop;
}

// Forces of one term on all cells of pop at r (springs and limiter read no frames, no grid).
Positions term_forces(const ForceTerm& term, const Population& pop, const Positions& r,
                      const NeighbourGrid* grid = nullptr) {
  Positions F = Positions::Zero(r.rows(), 2);
  BodyAxes fr;
  const ForceContext ctx{pop, r, fr, grid};
  term.add(ctx, 0, pop.cells(), F);
  return F;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Signed bending angle at the middle particle, computed independently of the code under
// test (acos of the cosine, sign of the cross product).
double bend_angle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d l1 = b - a, l2 = c - b;
  const double cs = std::clamp(l1.dot(l2) / (l1.norm() * l2.norm()), -1.0, 1.0);
  const double ang = std::acos(cs);
  return cross(l1, l2) >= 0 ? ang : -ang;
}

double angular_energy(const Positions& r, double k_a) {
  double E = 0;
  for (Eigen::Index i = 0; i + 2 < r.rows(); ++i) {
    const double a = bend_angle(r.row(i), r.row(i + 1), r.row(i + 2));
    E += 0.5 * k_a * a * a;
  }
  return E;
}

// A random bent chain of n particles, bond lengths l0*(1 +- 20%), bends up to +-max_bend.
Positions random_chain(Rng& rng, int n, double l0, double max_bend) {
  Positions r(n, 2);
  r.row(0) = Eigen::Vector2d(rng.uniform(-1e-6, 1e-6), rng.uniform(-1e-6, 1e-6));
  double th = rng.uniform(0, 2 * M_PI);
  for (int i = 1; i < n; ++i) {
    if (i > 1) th += rng.uniform(-max_bend, max_bend);
    const double len = l0 * rng.uniform(0.8, 1.2);
    r.row(i) = r.row(i - 1) + len * Eigen::RowVector2d(std::cos(th), std::sin(th));
  }
  return r;
}

}  // namespace

TEST_CASE("LinearSpring: stretched pulls together, compressed pushes apart, |F| = k^l |l - l0|, sum zero") {
  const CellParams cell;
  const double l0 = cell.l0(), k = cell.k_l;
  const LinearSpring ls(k, l0);
  Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const double th = rng.uniform(0, 2 * M_PI);
    const double stretch = rng.uniform(0.5, 1.5);  // l / l0
    const Eigen::Vector2d u(std::cos(th), std::sin(th)), a(rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-5, 1e-5));
    const Population pop = chain({a, a + stretch * l0 * u});
    const Positions F = term_forces(ls, pop, pop.r);
    const Eigen::Vector2d f0 = F.row(0), f1 = F.row(1);
    const double l = (pop.r.row(1) - pop.r.row(0)).norm();
    CAPTURE(stretch);
    // magnitude k^l |l - l0| to 1e-12 relative
    CHECK(f0.norm() == doctest::Approx(k * std::abs(l - l0)).epsilon(1e-12));
    // direction: along the spring; towards the partner when stretched, away when compressed
    const double along = f0.dot(u) / f0.norm();
    CHECK(std::abs(along) == doctest::Approx(1.0).epsilon(1e-12));
    if (stretch > 1.0 + 1e-9) CHECK(along > 0);  // particle 0 pulled towards particle 1 (+u)
    if (stretch < 1.0 - 1e-9) CHECK(along < 0);  // pushed away (-u)
    // Newton's third law, bit-exact
    CHECK((f0 + f1).norm() == 0.0);
  }
  // A whole random chain: total force zero (1e-12 of the largest force).
  for (int trial = 0; trial < 20; ++trial) {
    Population p;
    p.resize(1, 10);
    p.r = random_chain(rng, 10, l0, 1.0);
    const Positions F = term_forces(ls, p, p.r);
    const double scale = F.rowwise().norm().maxCoeff();
    CHECK(F.colwise().sum().norm() <= 1e-12 * scale);
  }
}

TEST_CASE("LinearSpring of zero length (coincident particles) pushes them apart with k^l l0 (MODEL.md D21)") {
  const double k = 1e-2, l0 = 0.5e-6;
  const LinearSpring spring(k, l0);
  // Particles 1 and 2 coincide in a chain along +x: spring 1 pushes them apart along +x.
  const Population pop = chain({{0, 0}, {l0, 0}, {l0, 0}, {2 * l0, 0}});
  const Positions F = term_forces(spring, pop, pop.r);
  CHECK(F(1, 0) == doctest::Approx(-k * l0));  // particle 1 backwards (springs 0 and 2 are at rest)
  CHECK(F(2, 0) == doctest::Approx(k * l0));   // particle 2 forwards
  CHECK(F.col(1).cwiseAbs().maxCoeff() == 0.0);
  CHECK(F.colwise().sum().norm() == 0.0);
  // A two-particle rod collapsed to a point: along +x (no other direction exists), still opposite.
  const Population rod = chain({{1e-6, 2e-6}, {1e-6, 2e-6}});
  const Positions G = term_forces(spring, rod, rod.r);
  CHECK(G(0, 0) == doctest::Approx(-k * l0));
  CHECK(G(1, 0) == doctest::Approx(k * l0));
  CHECK(G.colwise().sum().norm() == 0.0);
  // The direction is the one a slightly separated pair gets: no flip once they come apart.
  Population near = chain({{0, 0}, {l0, 0}, {l0 + 1e-15, 0}, {2 * l0, 0}});
  const Positions H = term_forces(spring, near, near.r);
  CHECK(H(2, 0) > 0);
  CHECK(H(2, 0) == doctest::Approx(k * l0).epsilon(1e-6));
}

TEST_CASE("bend_atan2: within 2 ulp of std::atan2 on its series' domain and across its edge, std::atan2 beyond") {
  Rng rng(3);
  const double ulp = std::numeric_limits<double>::epsilon();
  double worst = 0;  // in units of the exact value's ulp
  for (int k = 0; k < 200000; ++k) {
    // Bends from 1e-9 rad to 0.25 (the series' edge is |y/x| = 0.2), both signs, any scale.
    const double a = std::copysign(std::pow(10.0, rng.uniform(-9, std::log10(0.25))), rng.uniform(-1, 1));
    const double len = std::pow(10.0, rng.uniform(-14, -10));
    const double x = len * std::cos(a), y = len * std::sin(a);
    const double ref = std::atan2(y, x), got = bend_atan2(y, x);
    worst = std::max(worst, std::abs(got - ref) / (std::abs(ref) * ulp));
  }
  CHECK(worst <= 2.0);
  CHECK(worst > 0);  // the series is not std::atan2 itself (else this test says nothing)
  CHECK(bend_atan2(0.0, 1e-12) == 0.0);
  CHECK(bend_atan2(-0.0, 1e-12) == 0.0);
  CHECK(bend_atan2(1e-12, 1e-12) == std::atan2(1e-12, 1e-12));  // 45 degrees: std::atan2
  CHECK(bend_atan2(1e-12, -1e-12) == std::atan2(1e-12, -1e-12));
  CHECK(std::isnan(bend_atan2(std::nan(""), 1.0)));
}

TEST_CASE("AngularSpring: zero net force and torque, |F_i| = k^a alpha / l_i, F = -grad (1/2) k^a alpha^2") {
  const CellParams cell;
  const double l0 = cell.l0(), ka = cell.k_a;
  const AngularSpring as(ka);
  Rng rng(21);
  for (int trial = 0; trial < 200; ++trial) {
    Population pop;
    pop.resize(1, 3);
    pop.r = random_chain(rng, 3, l0, 3.0);  // bends up to +-3 rad (below pi: atan2 branch stays put)
    const Positions F = term_forces(as, pop, pop.r);
    const Eigen::Vector2d r0 = pop.r.row(0), r1 = pop.r.row(1), r2 = pop.r.row(2);
    const double alpha = bend_angle(r0, r1, r2);
    CAPTURE(alpha);
    const double scale = F.rowwise().norm().sum();
    // sum of forces zero, to 1e-12 relative
    CHECK(F.colwise().sum().norm() <= 1e-12 * scale);
    // torque about an arbitrary point zero, to 1e-12 relative
    const Eigen::Vector2d p(rng.uniform(-2e-6, 2e-6), rng.uniform(-2e-6, 2e-6));
    double tau = 0, tau_scale = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d arm = pop.r.row(i).transpose() - p, f = F.row(i);
      tau += cross(arm, f);
      tau_scale += arm.norm() * f.norm();
    }
    CHECK(std::abs(tau) <= 1e-12 * tau_scale);
    // magnitudes: k^a |alpha| / l_i on the end particles (1e-9: acos vs atan2 of the angle)
    CHECK(Eigen::Vector2d(F.row(0)).norm() == doctest::Approx(ka * std::abs(alpha) / (r1 - r0).norm()).epsilon(1e-9));
    CHECK(Eigen::Vector2d(F.row(2)).norm() == doctest::Approx(ka * std::abs(alpha) / (r2 - r1).norm()).epsilon(1e-9));
    // F = -grad E, E = (1/2) k^a alpha^2, central differences with h = 1e-6 l0 (relative 1e-6)
    const double h = 1e-6 * l0;
    double gscale = F.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i)
      for (int d = 0; d < 2; ++d) {
        Positions rp = pop.r, rm = pop.r;
        rp(i, d) += h;
        rm(i, d) -= h;
        const double g = (angular_energy(rp, ka) - angular_energy(rm, ka)) / (2 * h);
        CHECK(F(i, d) == doctest::Approx(-g).epsilon(1e-6).scale(gscale));
      }
    // the forces straighten: a small move along F lowers the energy and |alpha|
    if (std::abs(alpha) > 1e-3) {
      const double step = 1e-4 * l0 / (F.cwiseAbs().maxCoeff());
      const Positions moved = pop.r + step * F;
      CHECK(angular_energy(moved, ka) < angular_energy(pop.r, ka));
      CHECK(std::abs(bend_angle(moved.row(0), moved.row(1), moved.row(2))) < std::abs(alpha));
    }
  }
}

TEST_CASE("AngularSpring on a 10-particle random chain: -grad of the summed bending energy, no net force/torque") {
  const CellParams cell;
  const double l0 = cell.l0(), ka = cell.k_a;
  const AngularSpring as(ka);
  Rng rng(22);
  for (int trial = 0; trial < 20; ++trial) {
    Population pop;
    pop.resize(1, 10);
    pop.r = random_chain(rng, 10, l0, 1.2);
    const Positions F = term_forces(as, pop, pop.r);
    CHECK(F.colwise().sum().norm() <= 1e-12 * F.rowwise().norm().sum());
    double tau = 0, tau_scale = 0;
    for (int i = 0; i < 10; ++i) {
      tau += cross(pop.r.row(i), F.row(i));
      tau_scale += Eigen::Vector2d(pop.r.row(i)).norm() * Eigen::Vector2d(F.row(i)).norm();
    }
    CHECK(std::abs(tau) <= 1e-12 * tau_scale);
    const double h = 1e-6 * l0, gscale = F.cwiseAbs().maxCoeff();
    for (int i = 0; i < 10; ++i)
      for (int d = 0; d < 2; ++d) {
        Positions rp = pop.r, rm = pop.r;
        rp(i, d) += h;
        rm(i, d) -= h;
        const double g = (angular_energy(rp, ka) - angular_energy(rm, ka)) / (2 * h);
        CHECK(F(i, d) == doctest::Approx(-g).epsilon(1e-6).scale(gscale));
      }
  }
}

TEST_CASE("BendingLimiter pushes r_i and r_{i+2} apart with k^c (W - d) when closer than W, else nothing") {
  const CellParams cell;
  const double l0 = cell.l0(), W = cell.W, kc = cell.k_c;
  const BendingLimiter bl(kc, W);
  for (double bend_deg : {10.0, 60.0, 100.0, 120.0, 150.0, 170.0}) {
    CAPTURE(bend_deg);
    const double b = bend_deg * M_PI / 180;
    const Population pop = chain({{0, 0}, {l0, 0}, {l0 + l0 * std::cos(b), l0 * std::sin(b)}});
    const Positions F = term_forces(bl, pop, pop.r);
    const Eigen::Vector2d d = pop.r.row(0) - pop.r.row(2);
    const double len = d.norm();
    if (len >= W) {
      CHECK(F.cwiseAbs().maxCoeff() == 0.0);
    } else {
      const Eigen::Vector2d f0 = F.row(0);
      CHECK(f0.norm() == doctest::Approx(kc * (W - len)).epsilon(1e-12));
      CHECK(f0.dot(d) / (f0.norm() * len) == doctest::Approx(1.0).epsilon(1e-12));  // away from r_2
      CHECK((f0 + Eigen::Vector2d(F.row(2))).norm() == 0.0);
      CHECK(Eigen::Vector2d(F.row(1)).norm() == 0.0);
    }
  }
  // 120 deg and sharper bring r_0 and r_2 within W = l0: make sure the active branch was exercised.
  const Population folded = chain({{0, 0}, {l0, 0}, {l0 * 0.5, l0 * 0.3}});
  CHECK(term_forces(bl, folded, folded.r).cwiseAbs().maxCoeff() > 0);
}

TEST_CASE("internal forces (springs + contacts + limiter) of a dense bent 50-cell population: zero total force and torque") {
  CellParams cell;
  const int cells = 50, N = cell.N;
  Rng rng(31);
  Population pop;
  pop.resize(cells, N);
  // Bent cells thrown into a 12 um square: many overlaps between and within cells.
  for (int c = 0; c < cells; ++c) {
    Positions rc = random_chain(rng, N, cell.l0(), 0.6);
    const Eigen::RowVector2d off(rng.uniform(0, 12e-6), rng.uniform(0, 12e-6));
    for (int i = 0; i < N; ++i) pop.r.row(c * N + i) = rc.row(i) + off;
    pop.ke[c] = rng.uniform() < 0.5 ? 1 : -1;
  }
  NeighbourGrid grid;
  grid.build(pop, pop.r, cell.W, 0.0);
  const LinearSpring ls(cell.k_l, cell.l0());
  const AngularSpring as(cell.k_a);
  const SegmentContact sc(cell.k_c, cell.W, 0.0);
  const BendingLimiter bl(cell.k_c, cell.W);
  const Positions Fc = term_forces(sc, pop, pop.r, &grid);
  int touched = 0;
  for (int p = 0; p < pop.particles(); ++p) touched += Fc.row(p).norm() > 0;
  CHECK(touched > 100);  // the population really is dense
  Positions F = Fc + term_forces(ls, pop, pop.r) + term_forces(as, pop, pop.r) + term_forces(bl, pop, pop.r);
  const double scale = F.rowwise().norm().sum();
  CHECK(F.colwise().sum().norm() <= 1e-12 * scale);
  double tau = 0, tau_scale = 0;
  for (int p = 0; p < pop.particles(); ++p) {
    tau += cross(pop.r.row(p), F.row(p));
    tau_scale += Eigen::Vector2d(pop.r.row(p)).norm() * Eigen::Vector2d(F.row(p)).norm();
  }
  CHECK(std::abs(tau) <= 1e-12 * tau_scale);
}

TEST_CASE("Model::degenerate_geometry: a spring shorter than l0/10 or a bend within 0.01 rad of pi, nothing else") {
  ModelParams m;
  m.cell.N = 4;
  const double l0 = m.cell.l0();
  const Model model(m);
  // Particles 0, 1, 2 on the x axis; particle 3 at angle `turn` from the +x direction at particle 2.
  auto shape = [&](double l1, double turn) {
    Population pop = chain({{0, 0}, {l0, 0}, {l0 + l1, 0}, {l0 + l1 + l0 * std::cos(turn), l0 * std::sin(turn)}});
    return pop;
  };
  auto degenerate = [&](const Population& p) { return model.degenerate_geometry(p, p.r); };
  CHECK_FALSE(degenerate(shape(l0, 0.0)));              // straight
  CHECK_FALSE(degenerate(shape(l0, M_PI / 2)));         // a right angle
  CHECK_FALSE(degenerate(shape(0.11 * l0, 0.0)));       // compressed to 11%
  CHECK(degenerate(shape(0.09 * l0, 0.0)));             // to 9%
  CHECK(degenerate(shape(0.0, 0.0)));                   // coincident particles
  CHECK(degenerate(shape(l0, M_PI)));                   // a hairpin
  CHECK(degenerate(shape(l0, M_PI - 0.005)));
  CHECK(degenerate(shape(l0, -M_PI + 0.005)));
  CHECK_FALSE(degenerate(shape(l0, M_PI - 0.02)));
  CHECK_FALSE(degenerate(shape(l0, -M_PI + 0.02)));
  Population two = shape(l0, 0.0);  // the last particle of a cell has no segment to the next cell's first
  Population pair;
  pair.resize(2, 4);
  pair.r.topRows(4) = two.r;
  pair.r.bottomRows(4) = two.r;
  pair.r.bottomRows(4).col(0).array() += 3 * l0;  // cell 1 starts on cell 0's end: no spring joins them
  CHECK_FALSE(degenerate(pair));
  Population nan = shape(l0, 0.0);
  nan.r(2, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(degenerate(nan));  // not a shape: the integrators reject non-finite states themselves
}
