// Contacts in the stiff integrator's Jacobian (docs/MODEL.md D74, solver.jacobian = "contacts"):
// each contact's stiffness on its own cell's particles, against finite differences of the
// contact forces; the drag's mobility; and rosenbrock with it against a tight dopri5.
#include <doctest/doctest.h>
#include <omp.h>

#include <cmath>
#include <string>

#include "myxo/cell_stiffness.hpp"
#include "myxo/init.hpp"
#include "myxo/laws/segment_contact.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/rng.hpp"
#include "myxo/scenario.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/segment.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;

namespace {

const CellParams kCell;

// The overlap of the contacts below: small, so that the terms the law leaves out of the stiffness
// (the turn of the force's direction, k^c (W - d)/d, and the shift of its point of action, both
// proportional to the force) are below the tests' relative tolerance of 1e-3.
constexpr double kOverlap = 1e-10;

// Cell 0 along x (particles at x = 0, -l, ...); cell 1 along y above it, its particle 0 at
// x = -4.3 l, W - kOverlap above cell 0: one contact, end of cell 1 on the interior of segment 4
// of cell 0 (parameter 0.3), along y. The springs are stretched to l = 1.001 l0: the segments i
// and i + 2 of a straight cell at rest lie W apart within rounding, and would touch.
Population tee() {
  const double stretch = 1.001;
  Population a = init::straight(kCell, 0.0, 0.0), b = init::straight(kCell, 0.0, -M_PI / 2);
  a.r *= stretch;
  b.r *= stretch;
  const int N = kCell.N;
  Population two = a;
  two.r.conservativeResize(2 * N, 2);
  const Eigen::RowVector2d at(-4.3 * stretch * kCell.l0(), kCell.W - kOverlap);
  for (int i = 0; i < N; ++i) two.r.row(N + i) = b.r.row(i) - b.r.row(0) + at;
  two.ke = {a.ke[0], b.ke[0]};
  two.restricted.assign(static_cast<size_t>(2 * N), 0);
  return two;
}

// One cell folded back on itself: particles 0-4 along x, 5 at W - kOverlap above 4, 6-9 back
// towards -x at 0.3 rad upwards. One contact within the cell, between particles 4 and 5 (the ends of
// segments 3 and 5), along y.
Population hairpin() {
  Population pop = init::straight(kCell, 0.0, 0.0);
  const double l0 = kCell.l0(), h = kCell.W - kOverlap;
  for (int i = 0; i < 5; ++i) pop.r.row(i) << i * l0, 0.0;
  for (int i = 5; i < kCell.N; ++i) pop.r.row(i) << (4 - (i - 5) * std::cos(0.3)) * l0, h + (i - 5) * l0 * std::sin(0.3);
  return pop;
}

Positions contact_forces(const Population& pop, const SegmentContact& sc) {
  NeighbourGrid grid;
  grid.build(pop, pop.r, kCell.W, 0.0);
  Positions F = Positions::Zero(pop.r.rows(), 2);
  BodyAxes ax;
  sc.add(ForceContext{pop, pop.r, ax, &grid}, 0, pop.cells(), F);
  return F;
}

// K(a y, b y) = dF_a,y / dr_b,y of the contact forces, by central differences.
double fd_yy(Population pop, const SegmentContact& sc, int a, int b) {
  const double h = 1e-13;
  pop.r(b, 1) += h;
  const double up = contact_forces(pop, sc)(a, 1);
  pop.r(b, 1) -= 2 * h;
  const double down = contact_forces(pop, sc)(a, 1);
  return (up - down) / (2 * h);
}

// The law's stiffness with the mobility 1 (isotropic drag of 1 N s/m): J = K.
Eigen::MatrixXd stiffness(const Population& pop, const SegmentContact& sc) {
  const int nb = 2 * pop.N;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nb, nb * pop.cells());
  NeighbourGrid grid;
  grid.build(pop, pop.r, kCell.W, 0.0);
  BodyAxes ax;
  ax.t.resize(pop.r.rows(), 2);
  ax.n.resize(pop.r.rows(), 2);
  compute_body_axes(pop, pop.r, 0, pop.cells(), ax);
  const AnisotropicDrag unit(1.0, 1.0);
  CellStiffness K(J, pop.N, 2, ax, unit, nullptr);
  CHECK(sc.add_cell_stiffness(ForceContext{pop, pop.r, ax, &grid}, 0, pop.cells(), K));
  return J;
}

// Entry (a y, b y) of J for particle rows a, b of one cell.
double yy(const Eigen::MatrixXd& J, int N, int a, int b) { return J(2 * (a % N) + 1, (a / N) * 2 * N + 2 * (b % N) + 1); }

}  // namespace

TEST_CASE("contact stiffness between cells (D74): twice each cell's own block of dF/dr") {
  const Population pop = tee();
  const SegmentContact sc(kCell.k_c, kCell.W, 0.0);
  REQUIRE(contact_forces(pop, sc).cwiseAbs().maxCoeff() > 0);
  const Eigen::MatrixXd J = stiffness(pop, sc);
  const int N = pop.N;
  const int rows[3] = {4, 5, N};  // cell 0's segment 4 and cell 1's particle 0
  for (int a : rows)
    for (int b : rows) {
      if (a / N != b / N) continue;  // the other cell's block is not in a block-diagonal Jacobian
      const double fd = fd_yy(pop, sc, a, b), k = yy(J, N, a, b);
      CAPTURE(a);
      CAPTURE(b);
      CHECK(std::abs(fd) > 0.01 * kCell.k_c);
      CHECK(k == doctest::Approx(2 * fd).epsilon(1e-3));
    }
  // The thesis's weights: (1 - P), P = 0.7, 0.3 on segment 4; the whole force on the end.
  CHECK(yy(J, N, 4, 4) == doctest::Approx(-2 * kCell.k_c * 0.7 * 0.7).epsilon(1e-9));
  CHECK(yy(J, N, N, N) == doctest::Approx(-2 * kCell.k_c).epsilon(1e-9));
  // Along y only: no x entries, no other particles.
  double rest = 0;
  for (int c = 0; c < J.cols(); ++c)
    for (int r = 0; r < J.rows(); ++r)
      if (r % 2 == 0 || c % 2 == 0) rest = std::max(rest, std::abs(J(r, c)));
  CHECK(rest < 1e-12 * kCell.k_c);
}

TEST_CASE("contact stiffness within one cell (D74): all four blocks, exactly dF/dr") {
  const Population pop = hairpin();
  const SegmentContact sc(kCell.k_c, kCell.W, 0.0);
  REQUIRE(contact_forces(pop, sc).cwiseAbs().maxCoeff() > 0);
  const Eigen::MatrixXd J = stiffness(pop, sc);
  for (int a : {4, 5})
    for (int b : {4, 5}) {
      CAPTURE(a);
      CAPTURE(b);
      const double fd = fd_yy(pop, sc, a, b);
      CHECK(std::abs(fd) == doctest::Approx(kCell.k_c).epsilon(1e-3));
      CHECK(yy(J, pop.N, a, b) == doctest::Approx(fd).epsilon(1e-3));
    }
}

TEST_CASE("Model::add_cell_stiffness: the stiffness times the drag's mobility at the state") {
  ModelParams m;  // Table 2.1: zeta^n = 2 zeta^t
  m.domain.periodic = false;
  const Population pop = tee();
  Model model(m);
  const int N = pop.N;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * N, 2 * N * 2);
  REQUIRE(model.add_cell_stiffness(pop, pop.r, J));
  // Cell 0's force is along its normal (1/zeta^n), cell 1's along its tangent (1/zeta^t).
  CHECK(yy(J, N, 4, 4) == doctest::Approx(-2 * kCell.k_c * 0.49 / m.cell.zeta_n()).epsilon(1e-9));
  CHECK(yy(J, N, N, N) == doctest::Approx(-2 * kCell.k_c / m.cell.zeta_t()).epsilon(1e-9));
  ModelParams mc = m;
  mc.contacts = false;
  Model without(mc);
  Eigen::MatrixXd J0 = Eigen::MatrixXd::Zero(2 * N, 2 * N * 2);
  CHECK_FALSE(without.add_cell_stiffness(pop, pop.r, J0));
  CHECK(J0.cwiseAbs().maxCoeff() == 0);
}

TEST_CASE("the blocks plus the kept couplings are the contacts' whole Jacobian: J_blocks U + Q U = dv/dr U") {
  ModelParams m;  // Table 2.1, anisotropic drag
  m.domain.periodic = false;
  const Population pop = tee();
  const int N = pop.N, nb = 2 * N;
  Model model(m);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nb, nb * 2);
  REQUIRE(model.add_cell_stiffness(pop, pop.r, J));
  Population apart = pop;
  for (int i = N; i < 2 * N; ++i) apart.r(i, 0) += 100e-6;
  Model model_apart(m);
  Eigen::MatrixXd Ja = Eigen::MatrixXd::Zero(nb, nb * 2);
  model_apart.add_cell_stiffness(apart, apart.r, Ja);
  CHECK(Ja.cwiseAbs().maxCoeff() == 0);  // no contact at all: no stiffness
  Rng rng(4);
  Positions U(pop.r.rows(), 2);
  for (Eigen::Index i = 0; i < U.rows(); ++i) U.row(i) << 0.0, rng.uniform(-1, 1);  // along the contact's n
  Positions QU, QUa;
  model.contact_residual(pop, U, QU);
  model_apart.contact_residual(apart, U, QUa);
  CHECK(QUa.cwiseAbs().maxCoeff() == 0);  // no pair between cells when apart
  CHECK(QU.cwiseAbs().maxCoeff() > 0);
  // The contacts' velocity (all terms less those within cells), differentiated along U.
  const auto contact_velocity = [&](const Positions& r) {
    Model fresh(m);
    Positions v, vc;
    fresh.velocity(pop, r, v);
    REQUIRE(fresh.cell_velocity(pop, r, vc));
    return Positions(v - vc);
  };
  const double eps = 1e-14;
  const Positions dv = (contact_velocity(pop.r + eps * U) - contact_velocity(pop.r - eps * U)) / (2 * eps);
  Positions JU = QU;
  for (int c = 0; c < 2; ++c) {
    const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(U.data() + c * nb, nb);
    const Eigen::VectorXd ju = J.middleCols(c * nb, nb) * u;
    for (int k = 0; k < nb; ++k) JU.data()[c * nb + k] += ju[k];
  }
  for (int a : {4, 5, N}) {
    CAPTURE(a);
    CHECK(std::abs(dv(a, 1)) > 1.0 * 1e-3);  // k^c / zeta ~ 1 1/s times |U| ~ 1e-3 or more
    CHECK(JU(a, 1) == doctest::Approx(dv(a, 1)).epsilon(1e-3));
  }
  CHECK((JU - dv).cwiseAbs().maxCoeff() <= 1e-3 * dv.cwiseAbs().maxCoeff());
}

TEST_CASE("rosenbrock with the contacts in its Jacobian, on a packed jam: as accurate, fewer steps") {
  // Movie 2.9's population (aligned, packed, 4e7 cm^-2), 40 cells: every particle has contacts.
  Scenario sc = load_scenario(std::string(MYXO_SOURCE_DIR) + "/scenarios/movie-2.9.toml");
  apply_overrides(sc, {"init.cells=40", "reversal.enabled=false"});
  const Population start = initial_population(sc, sc.model);
  ModelParams mref = sc.model;
  mref.solver.integrator = "dopri5";
  mref.solver.atol = 2.5e-13;
  Simulation ref(mref, start, 1, 1);
  ref.advance_to(20.0);
  const std::string jacobians[2] = {"cells", "contacts"};
  long steps[2];
  for (int j = 0; j < 2; ++j) {
    ModelParams mr = sc.model;
    mr.solver.integrator = "rosenbrock";
    mr.solver.atol = 2.5e-10;
    mr.solver.jacobian = jacobians[j];
    Simulation s(mr, start, 1, 1);
    s.advance_to(20.0);
    const double err = test::max_distance(ref.population().r, s.population().r, mr.domain.side);
    steps[j] = s.stats().accepted + s.stats().rejected;
    MESSAGE(jacobians[j] << ": " << s.stats().accepted << " steps (" << s.stats().rejected << " rejected), "
                         << s.stats().rhs_evaluations << " rhs, error at 20 s " << err / mr.solver.atol << " atol");
    CHECK(err <= 5 * mr.solver.atol);
  }
  CHECK(2 * steps[1] < steps[0]);
}

TEST_CASE("the contacts' Jacobian and its couplings: 1 and 2 threads bit-identical") {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = std::sqrt(300 / 5e10);
  Rng rng(3);
  Population pop = init::random(m.cell, 300, m.domain.side, false, rng);  // 10 blocks of 32 cells
  for (int p = 0; p < pop.particles(); ++p) pop.r(p, 0) += rng.uniform(-0.5, 0.5) * m.cell.W;
  Positions U(pop.r.rows(), 2);
  for (Eigen::Index i = 0; i < U.rows(); ++i) U.row(i) << rng.uniform(-1, 1), rng.uniform(-1, 1);
  Eigen::MatrixXd J[2];
  Positions QU[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    Model model(m);
    J[t] = Eigen::MatrixXd::Zero(2 * pop.N, 2 * pop.N * pop.cells());
    REQUIRE(model.add_cell_stiffness(pop, pop.r, J[t]));
    model.contact_residual(pop, U, QU[t]);
  }
  CHECK(J[0].cwiseAbs().maxCoeff() > 0);
  CHECK(QU[0].cwiseAbs().maxCoeff() > 0);
  CHECK((J[0].array() == J[1].array()).all());
  CHECK((QU[0].array() == QU[1].array()).all());
}
