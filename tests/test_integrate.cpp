// Integrators: the stiff Rosenbrock-W method against Dormand-Prince on a linear
// stiff ODE and on the myxo model; Dormand-Prince stiffness detection.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/LU>

#include "myxo/block_lu.hpp"
#include "myxo/body_axes.hpp"
#include "myxo/force_law.hpp"
#include "myxo/laws/substratum.hpp"
#include "myxo/dopri5.hpp"
#include "myxo/init.hpp"
#include "myxo/rng.hpp"
#include "myxo/model.hpp"
#include "myxo/rosenbrock.hpp"
#include "myxo/segment.hpp"
#include "myxo/simulation.hpp"
#include "myxo/step_controller.hpp"
#include "support/test_support.hpp"

using namespace myxo;

namespace {

// y' = A_r y per row r (2x2 block), eigenvalues -1 and -1e4, eigenvectors at
// angles th_r and th_r + 1 (not orthogonal: a non-normal block).
struct LinearStiff final : OdeSystem {
  int rows;
  std::vector<Eigen::Matrix2d> A, V;
  long calls = 0;
  explicit LinearStiff(int n) : rows(n) {
    for (int r = 0; r < n; ++r) {
      const double th = 0.3 + 0.7 * r;
      Eigen::Matrix2d v;
      v << std::cos(th), std::cos(th + 1), std::sin(th), std::sin(th + 1);
      V.push_back(v);
      A.push_back(v * Eigen::Vector2d(-1.0, -1e4).asDiagonal() * v.inverse());
    }
  }
  void rhs(double, const Positions& y, Positions& f) override {
    ++calls;
    f.resize(y.rows(), 2);
    for (int r = 0; r < rows; ++r) f.row(r) = A[r] * Eigen::Vector2d(y(r, 0), y(r, 1));
  }
  int block_rows() const override { return 1; }
  Positions exact(const Positions& y0, double t) const {
    Positions y(rows, 2);
    for (int r = 0; r < rows; ++r)
      y.row(r) = V[r] * Eigen::Vector2d(std::exp(-t), std::exp(-1e4 * t)).asDiagonal() * V[r].inverse() *
                 Eigen::Vector2d(y0(r, 0), y0(r, 1));
    return y;
  }
};

Positions linear_start(int rows) {
  Positions y(rows, 2);
  for (int r = 0; r < rows; ++r) y.row(r) << 1.0 + 0.1 * r, -0.5 + 0.2 * r;
  return y;
}

double integrate(Integrator& integ, OdeSystem& sys, Positions& y, double t_end) {
  double t = 0;
  while (t < t_end) integ.step(sys, t, y, t_end - t);
  return t;
}

// The myxo model as an OdeSystem, for looking at an integrator directly.
struct ModelSystem final : OdeSystem {
  Model model;
  Population pop;
  ModelSystem(const ModelParams& m, Population p) : model(m), pop(std::move(p)) {}
  void rhs(double, const Positions& y, Positions& f) override { model.velocity(pop, y, f); }
  int block_rows() const override { return pop.N; }
};

ModelParams single_cell(double k_a, const char* integrator, double atol) {
  ModelParams m = myxo::test::open_plane(integrator);
  m.cell.k_a = k_a;
  m.solver.atol = atol;
  return m;
}

// BlockLU on the blocks of J (nb x nb each, side by side) with shift d, for a random right-hand
// side: every block's solution is Eigen's PartialPivLU's and has a small residual.
void check_block_lu(const Eigen::MatrixXd& J, int nb, int blocks, double d, Rng& rng) {
  Eigen::VectorXd b(nb * blocks);
  for (Eigen::Index k = 0; k < b.size(); ++k) b[k] = rng.uniform(-1, 1);
  BlockLU lu;
  lu.factorize(J.data(), nb, blocks, d);
  Eigen::VectorXd x = b;
  lu.solve_in_place(x.data());
  double worst = 0;
  for (int c = 0; c < blocks; ++c) {
    Eigen::MatrixXd M = -J.middleCols(static_cast<Eigen::Index>(c) * nb, nb);
    M.diagonal().array() += d;
    const Eigen::VectorXd xc = x.segment(static_cast<Eigen::Index>(c) * nb, nb);
    const Eigen::VectorXd ref = M.partialPivLu().solve(b.segment(static_cast<Eigen::Index>(c) * nb, nb));
    worst = std::max(worst, (xc - ref).norm() / ref.norm());
    CHECK((M * xc - b.segment(static_cast<Eigen::Index>(c) * nb, nb)).norm() <= 1e-10 * (M.norm() * xc.norm()));
  }
  CHECK(worst <= 1e-9);
  // Another shift on the same J, its blocks' bands taken from the call before: the factors of a
  // fresh factorization bit for bit.
  lu.factorize(J.data(), nb, blocks, 1.7 * d, /*same_J=*/true);
  BlockLU fresh;
  fresh.factorize(J.data(), nb, blocks, 1.7 * d);
  Eigen::VectorXd x1 = b, x2 = b;
  lu.solve_in_place(x1.data());
  fresh.solve_in_place(x2.data());
  CHECK(std::memcmp(x1.data(), x2.data(), sizeof(double) * static_cast<size_t>(b.size())) == 0);
}

}  // namespace

TEST_CASE("BlockLU solves (d I - J_c) x = b per block as Eigen's PartialPivLU does, at fixed and other sizes") {
  Rng rng(9);
  for (int nb : {4, 6, 20, 30, 8}) {  // 8: the run-time-size path
    CAPTURE(nb);
    const int blocks = 70;  // over 64: the threaded path
    Eigen::MatrixXd J(nb, nb * blocks);
    for (Eigen::Index k = 0; k < J.size(); ++k) J.data()[k] = rng.uniform(-1, 1);
    const double d = 0.5;  // not diagonally dominant: pivoting matters
    J(0, 0) = d;           // M(0, 0) = 0 in block 0: solvable only with a row swap
    check_block_lu(J, nb, blocks, d, rng);
  }
  // Blocks within a cell's band (half-bandwidth 5 at N = 10 in 2D, 8 in 3D: the banded path),
  // some with one entry just outside it (the dense path), all needing row swaps.
  for (const auto& [nb, band] : {std::pair{20, 5}, std::pair{30, 8}}) {
    CAPTURE(nb);
    const int blocks = 70;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nb, nb * blocks);
    for (int c = 0; c < blocks; ++c)
      for (int j = 0; j < nb; ++j)
        for (int i = std::max(0, j - band); i <= std::min(nb - 1, j + band); ++i)
          J(i, c * nb + j) = rng.uniform(-1, 1);
    const double d = 0.5;
    for (int c = 0; c < blocks; ++c) J(0, c * nb) = d;  // M(0, 0) = 0: row swaps from the start
    for (int c = 0; c < blocks; c += 7) J(nb - 1, c * nb + nb - 2 - band) = 0.3;  // outside: dense
    check_block_lu(J, nb, blocks, d, rng);
  }
  // A singular block gives non-finite values (which the integrator rejects), not a crash.
  Eigen::MatrixXd J = Eigen::MatrixXd::Identity(4, 4);
  BlockLU lu;
  lu.factorize(J.data(), 4, 1, 1.0);  // d I - J = 0
  Eigen::Vector4d x(1, 2, 3, 4);
  lu.solve_in_place(x.data());
  CHECK_FALSE(x.allFinite());
}

TEST_CASE("linear stiff ODE: rosenbrock error within tolerance-proportional bounds, far fewer steps than dopri5") {
  LinearStiff sys(4);
  const Positions y0 = linear_start(4);
  const double t_end = 3.0;
  const Positions exact = sys.exact(y0, t_end);
  double previous_error = 0;
  // Order 3: the smooth e^-t mode needs h ~ atol^(1/3), so the advantage narrows as atol shrinks.
  const std::pair<double, int> cases[] = {{1e-5, 50}, {1e-7, 15}, {1e-9, 3}};
  for (const auto& [atol, fewer] : cases) {
    CAPTURE(atol);
    Rosenbrock ros(atol, 1.0, 1e-4, 1e-14);
    Dopri5 dp(atol, 1.0, 1e-4, 1e-14);
    Positions yr = y0, yd = y0;
    sys.calls = 0;
    integrate(ros, sys, yr, t_end);
    CHECK(sys.calls == ros.stats().rhs_evaluations);  // finite-difference Jacobian calls included
    integrate(dp, sys, yd, t_end);
    const double err_r = (yr - exact).cwiseAbs().maxCoeff(), err_d = (yd - exact).cwiseAbs().maxCoeff();
    MESSAGE("atol " << atol << ": rosenbrock err " << err_r << " in " << ros.stats().accepted << " steps ("
                    << ros.stats().rejected << " rejected); dopri5 err " << err_d << " in " << dp.stats().accepted);
    CHECK(err_r <= 20 * atol);
    CHECK(err_r > 0);
    CHECK(err_d <= 20 * atol);
    // dopri5 is held to h <= 3.3e-4 s by the -1e4 eigenvalue: ~9000 steps.
    CHECK(dp.stats().accepted > 8000);
    CHECK(ros.stats().accepted * fewer < dp.stats().accepted);
    CHECK(ros.max_accepted_error() <= 1.0);
    // error decreases with the tolerance
    if (previous_error > 0) CHECK(err_r < 0.5 * previous_error);
    previous_error = err_r;
  }
}

TEST_CASE("rosenbrock steps explicitly exactly while the system calls the state degenerate, then implicitly") {
  // y' = -y per coordinate; "degenerate" while y(0,0) > 0.9 (up to t = ln(1/0.9) = 0.105 s).
  struct Decay final : OdeSystem {
    bool flag = true;
    long calls = 0;
    void rhs(double, const Positions& y, Positions& f) override {
      ++calls;
      f = -y;
    }
    int block_rows() const override { return 1; }
    bool degenerate(const Positions& y) const override { return flag && y(0, 0) > 0.9; }
  };
  for (const bool flag : {true, false}) {
    CAPTURE(flag);
    Decay sys;
    sys.flag = flag;
    Rosenbrock ros(1e-8, 0.5, 1e-4, 1e-12);
    Positions y = Positions::Ones(3, 2);
    double t = 0;
    while (t < 2.0) {
      const bool was = sys.degenerate(y);
      const long before = ros.explicit_steps();
      ros.step(sys, t, y, 2.0 - t);
      CHECK((ros.explicit_steps() - before) == (was ? 1 : 0));
    }
    CHECK(sys.calls == ros.stats().rhs_evaluations);  // the explicit steps' evaluations are counted
    CHECK(ros.stats().accepted > ros.explicit_steps());
    CHECK(std::abs(y(0, 0) - std::exp(-2.0)) < 20 * 1e-8);
    if (flag) {
      CHECK(ros.explicit_steps() > 5);  // dopri5 at 1e-8 needs several steps for 0.105 s
    } else {
      CHECK(ros.explicit_steps() == 0);
    }
    CHECK(ros.max_accepted_error() <= 1.0);
  }
}

TEST_CASE("rosenbrock: a second degenerate stretch after implicit steps starts its explicit steps afresh") {
  // Degenerate while y(0,0) is in (0.9, 1] or in (0.5, 0.6]: explicit, implicit, explicit, implicit.
  // The embedded Dormand-Prince reuses its last derivative (first same as last); from the first
  // stretch that would be f at y = 0.9, not at 0.6.
  struct TwoStretches final : OdeSystem {
    long calls = 0;
    void rhs(double, const Positions& y, Positions& f) override {
      ++calls;
      f = -y;
    }
    int block_rows() const override { return 1; }
    bool degenerate(const Positions& y) const override {
      return (y(0, 0) > 0.9) || (y(0, 0) > 0.5 && y(0, 0) <= 0.6);
    }
  } sys;
  Rosenbrock ros(1e-8, 0.5, 1e-4, 1e-12);
  Positions y = Positions::Ones(2, 2);
  double t = 0;
  long explicit_in_second = 0;
  while (t < 1.5) {
    const bool second = y(0, 0) > 0.5 && y(0, 0) <= 0.6;
    const long before = ros.explicit_steps();
    ros.step(sys, t, y, 1.5 - t);
    if (second) explicit_in_second += ros.explicit_steps() - before;
  }
  CHECK(explicit_in_second > 0);
  CHECK(std::abs(y(0, 0) - std::exp(-1.5)) < 2 * 1e-8);  // 2.7e-9; with the stale derivative 2.7e-7
  CHECK(sys.calls == ros.stats().rhs_evaluations);
}

TEST_CASE("rosenbrock: reset() (an event changed the right-hand side) also resets the explicit steps") {
  // Always degenerate; y' = -k y with k switched from 1 to 3 at t = 0.5 by an "event".
  struct Switched final : OdeSystem {
    double k = 1;
    void rhs(double, const Positions& y, Positions& f) override { f = -k * y; }
    int block_rows() const override { return 1; }
    bool degenerate(const Positions&) const override { return true; }
  } sys;
  Rosenbrock ros(1e-8, 0.5, 1e-4, 1e-12);
  Positions y = Positions::Ones(2, 2);
  double t = 0;
  while (t < 0.5) ros.step(sys, t, y, 0.5 - t);
  sys.k = 3;
  ros.reset();
  while (t < 1.0) ros.step(sys, t, y, 1.0 - t);
  CHECK(ros.explicit_steps() == ros.stats().accepted);
  CHECK(std::abs(y(0, 0) - std::exp(-0.5 - 3 * 0.5)) < 2 * 1e-8);
  // set_next_step() reaches the explicit steps (the driver retries a step that moved a particle
  // beyond W/4 with a shorter one; ignoring it looped forever on a collapsed N = 2 rod).
  const double before = t;
  ros.set_next_step(1e-5);
  const double h = ros.step(sys, t, y, 1.0);
  CHECK(h <= 1e-5);
  CHECK(t == doctest::Approx(before + h));
}

TEST_CASE("rosenbrock never accepts a step with a non-finite error: it stops with IntegrationError") {
  // f is NaN beyond t = 1: no step may end (or be evaluated) past it and be accepted.
  struct Singular final : OdeSystem {
    void rhs(double t, const Positions& y, Positions& f) override {
      f = -y;
      if (t > 1.0) f.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    int block_rows() const override { return 1; }
  } sys;
  Rosenbrock ros(1e-8, 0.5, 1e-3, 1e-10);
  Positions y = Positions::Ones(3, 2);
  double t = 0;
  CHECK_THROWS_AS(
      {
        for (int i = 0; i < 100000; ++i) ros.step(sys, t, y, 10.0 - t);
      },
      IntegrationError);
  CHECK(y.allFinite());
  CHECK(t <= 1.0);
  CHECK(std::isfinite(ros.max_accepted_error()));
  CHECK(ros.max_accepted_error() <= 1.0);
}

TEST_CASE("dopri5 never accepts a step with a non-finite error: it stops with IntegrationError") {
  struct Singular final : OdeSystem {
    void rhs(double t, const Positions& y, Positions& f) override {
      f = -y;
      if (t > 1.0) f.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  } sys;
  Dopri5 dp(1e-8, 0.5, 1e-3, 1e-10);
  Positions y = Positions::Ones(3, 2);
  double t = 0;
  CHECK_THROWS_AS(
      {
        for (int i = 0; i < 100000; ++i) dp.step(sys, t, y, 10.0 - t);
      },
      IntegrationError);
  CHECK(y.allFinite());
  CHECK(t <= 1.0);
  CHECK(dp.stats().accepted > 0);
  CHECK(dp.max_accepted_error() > 0);
  CHECK(std::isfinite(dp.max_accepted_error()));
  CHECK(dp.max_accepted_error() <= 1.0);
}

// One row NaN from the start, the others decaying: the error estimate's max may skip the NaN
// (Eigen's maxCoeff does not propagate it), so the new state decides. Both integrators must cut
// the step down to the floor and stop (dopri5 used to grow h on such rejections and never stop),
// and failed_row() names the NaN row. The rhs stops the test with another error if they loop.
TEST_CASE("a NaN in one row only: both integrators stop at the floor and name that row") {
  struct OneNaN final : OdeSystem {
    long calls = 0;
    void rhs(double, const Positions& y, Positions& f) override {
      if (++calls > 100000) throw std::runtime_error("integrator does not stop");
      f = -y;
      f(2, 1) = std::numeric_limits<double>::quiet_NaN();
    }
    int block_rows() const override { return 1; }
  };
  for (int which = 0; which < 2; ++which) {
    CAPTURE(which);
    OneNaN sys;
    std::unique_ptr<Integrator> integ;
    if (which == 0)
      integ = std::make_unique<Dopri5>(1e-8, 0.5, 1e-3, 1e-10);
    else
      integ = std::make_unique<Rosenbrock>(1e-8, 0.5, 1e-3, 1e-10);
    Positions y = Positions::Ones(4, 2);
    double t = 0;
    CHECK_THROWS_AS(integ->step(sys, t, y, 1.0), IntegrationError);
    CHECK(t == 0);
    CHECK(integ->failed_row() == 2);
  }
}

TEST_CASE("StepController: next step 0.9 h err^(-1/order), in [h/5, 5h], <= h after a rejection; the floor") {
  for (const int order : {5, 3}) {
    StepController ctl("Test", 1.0, 100.0, 1e-3, order);
    StepStats st;
    const Positions ok = Positions::Constant(3, 2, std::pow(0.5, order)), big = Eigen::Vector3d(1e9, 2e9, 1e9).asDiagonal() * ok;
    CHECK((ctl.first_attempt(1.0, 50.0) == 1.0 && ctl.judge(ok, ok) && ctl.accept(1.0, st) == doctest::Approx(1.8)));
    CHECK((!ctl.judge(big, ok) && ctl.reject(1.0, st) == 0.2 && ctl.judge(ok, ok) && ctl.accept(1.0, st) == 1.0));
    int row = -1;
    CHECK_THROWS_WITH_AS(ctl.check_floor(1e-4, 1.0, 0, row), doctest::Contains("Test step collapsed"), IntegrationError);
    CHECK((row == 1 && st.accepted == 2 && st.rejected == 1 && ctl.max_accepted_error() == std::pow(0.5, order)));
  }
}

TEST_CASE("make_integrator knows dopri5 and rosenbrock") {
  SolverParams s;
  s.integrator = "rosenbrock";
  CHECK(make_integrator(s, 1.0)->name() == "rosenbrock");
  s.integrator = "dopri5";
  CHECK(make_integrator(s, 1.0)->name() == "dopri5");
  s.integrator = "euler";
  CHECK_THROWS_AS(make_integrator(s, 1.0), std::invalid_argument);
}

TEST_CASE("one free cell with rosenbrock: glides at v_b, matches a tight dopri5 reference, 1/20 of the steps") {
  const double atol = 2.5e-10;
  for (double k_a : {1e-15, 1e-14}) {
    CAPTURE(k_a);
    ModelParams mr = single_cell(k_a, "rosenbrock", atol);
    const Population start = init::straight(mr.cell, 0.1, 0.3);
    Simulation ros(mr, start, 1, 1);
    ros.advance_to(10.0);  // let the offset relax
    const Eigen::Vector2d a = ros.population().r.row(0);
    ros.advance_to(70.0);
    const Eigen::Vector2d b = ros.population().r.row(0);
    CHECK((b - a).norm() / 60.0 == doctest::Approx(mr.cell.v_b).epsilon(0.01));

    ModelParams md = single_cell(k_a, "dopri5", atol);
    Simulation dp(md, start, 1, 1);
    dp.advance_to(10.0);
    dp.advance_to(70.0);
    ModelParams mref = single_cell(k_a, "dopri5", 2.5e-13);
    Simulation ref(mref, start, 1, 1);
    ref.advance_to(10.0);
    ref.advance_to(70.0);

    const double err = (ros.population().r - ref.population().r).rowwise().norm().maxCoeff();
    const double err_dp = (dp.population().r - ref.population().r).rowwise().norm().maxCoeff();
    MESSAGE("k_a " << k_a << ": rosenbrock " << ros.stats().accepted << " steps (" << ros.stats().rejected
                   << " rejected, " << ros.stats().rhs_evaluations << " rhs), error " << err / atol
                   << " atol; dopri5 " << dp.stats().accepted << " steps, error " << err_dp / atol << " atol");
    CHECK(err <= 5 * atol);
    CHECK(ros.stats().accepted * 20 <= dp.stats().accepted);
  }
}

TEST_CASE("a 20-cell periodic population with contacts runs stably with rosenbrock") {
  ModelParams m;  // Table 2.1, rigid, reversals on
  m.domain.periodic = true;
  m.domain.side = 20e-6;
  m.solver.integrator = "rosenbrock";
  Rng rng(5);
  const Population start = init::random(m.cell, 20, m.domain.side, false, rng);
  Simulation sim(m, start, 3, 1);
  CHECK_NOTHROW(sim.advance_to(120.0));
  CHECK(sim.population().r.allFinite());
  CHECK(sim.stats().reversals > 0);
  // contacts keep cells apart: no cell has passed through another
  CHECK(init::min_separation(sim.population(), m.domain.side) > 0.5 * m.cell.W);
  MESSAGE("20 cells, 120 s: " << sim.stats().accepted << " steps, " << sim.stats().rejected << " rejected, "
                              << sim.stats().rhs_evaluations << " rhs");

  // The integrator itself: every accepted error estimate finite and <= 1.
  ModelParams mi = m;
  mi.reversal.enabled = false;
  ModelSystem sys(mi, start);
  Rosenbrock ros(m.solver.atol, 0.999 * m.max_step(), m.solver.initial_step, m.solver.min_step);
  Positions y = start.r;
  double t = 0;
  while (t < 60.0) {
    ros.step(sys, t, y, 60.0 - t);
    sys.pop.r = y;
    wrap_cells_into_box(sys.pop, m.domain.side);
    y = sys.pop.r;
  }
  CHECK(y.allFinite());
  CHECK(std::isfinite(ros.max_accepted_error()));
  CHECK(ros.max_accepted_error() <= 1.0);
  CHECK(ros.jacobian_evaluations() >= 1);
  CHECK(ros.jacobian_evaluations() < ros.stats().accepted);  // reused across steps (W-method)
}

TEST_CASE("dopri5 reports stiffness on a single cell at k^a = 1e-14, not on a non-stiff problem") {
  ModelParams m = single_cell(1e-14, "dopri5", 2.5e-10);
  ModelSystem sys(m, init::straight(m.cell, 0.1, 0.3));
  Dopri5 dp(m.solver.atol, m.max_step(), m.solver.initial_step, m.solver.min_step);
  Positions y = sys.pop.r;
  CHECK_FALSE(dp.stiff_detected());
  CHECK(dp.advice().empty());
  integrate(dp, sys, y, 5.0);
  MESSAGE("last h*|lambda| estimate " << dp.last_h_lambda());
  CHECK(dp.stiff_detected());
  CHECK(dp.advice().find("rosenbrock") != std::string::npos);

  struct Decay final : OdeSystem {
    void rhs(double, const Positions& y, Positions& f) override { f = -y; }
  } decay;
  Dopri5 calm(1e-10, 10.0, 1e-3, 1e-14);
  Positions z = Positions::Ones(2, 2);
  integrate(calm, decay, z, 5.0);
  CHECK_FALSE(calm.stiff_detected());
  CHECK(calm.advice().empty());
}

TEST_CASE("Model::cell_velocity is the velocity of the terms within cells: contacts left out, all else bit for bit") {
  ModelParams m;  // Table 2.1: springs, distributed engine, contacts, bending limiter
  m.domain.periodic = true;
  m.domain.side = 20e-6;
  Population pop = init::straight(m.cell, 0.1, 0.2);
  Population two = pop;
  two.r.conservativeResize(2 * pop.N, 2);
  for (int i = 0; i < pop.N; ++i) two.r.row(pop.N + i) = pop.r.row(i) + Eigen::RowVector2d(0.3 * m.cell.L, 0.6 * m.cell.W);
  two.ke = {pop.ke[0], pop.ke[0]};
  two.restricted.assign(static_cast<size_t>(2 * pop.N), 0);
  REQUIRE(init::min_separation(two, m.domain.side) < m.cell.W);  // they overlap: contacts act
  Model with(m);
  Positions v_all, v_cells;
  with.velocity(two, two.r, v_all);
  REQUIRE(with.cell_velocity(two, two.r, v_cells));
  ModelParams mc = m;
  mc.contacts = false;
  Model without(mc);
  Positions v_nocontact;
  without.velocity(two, two.r, v_nocontact);
  CHECK((v_cells.array() == v_nocontact.array()).all());
  CHECK((v_all - v_cells).cwiseAbs().maxCoeff() > 1e-3 * v_cells.cwiseAbs().maxCoeff());
}

TEST_CASE("rosenbrock: the within-cell Jacobian needs fewer evaluations than the whole-rhs one, same accuracy") {
  ModelParams m;  // Table 2.1, rigid; 40 cells in 20 um, no reversals: only contacts couple cells
  m.domain.periodic = true;
  m.domain.side = 20e-6;
  m.reversal.enabled = false;
  Rng rng(7);
  const Population start = init::random(m.cell, 40, m.domain.side, false, rng);
  ModelParams mref = m;
  mref.solver.atol = 2.5e-13;
  Simulation ref(mref, start, 1, 1);
  ref.advance_to(20.0);
  const std::string jacobians[2] = {"cells", "full"};
  long evals[2];
  for (int j = 0; j < 2; ++j) {
    const std::string& jac = jacobians[j];
    ModelParams mr = m;
    mr.solver.integrator = "rosenbrock";
    mr.solver.jacobian = jac;
    Simulation s(mr, start, 1, 1);
    s.advance_to(20.0);
    const double err = test::max_distance(ref.population().r, s.population().r, m.domain.side);
    evals[j] = s.stats().rhs_evaluations;
    MESSAGE(jac << ": " << s.stats().accepted << " steps (" << s.stats().rejected << " rejected), "
                << s.stats().rhs_evaluations << " rhs, error at 20 s " << err / m.solver.atol << " atol");
    CHECK(err <= 5 * m.solver.atol);  // 1.08 (cells) and 0.90 (full) atol when written
  }
  CHECK(2 * evals[0] < evals[1]);
}

// ---- grouped differences (docs/NUMERICS.md "Grouped differences") ----

namespace {
// One cell of N = 10, bent and stretched unevenly, with one sharp bend (2.3 rad at particle 5:
// r_4 and r_6 closer than W, so the limiter acts), in D dimensions (3D: z below W/2, so that
// the substratum pushes every particle).
Population bent_cell(int D, Rng& rng) {
  Population pop;
  pop.resize(1, 10, D);
  double angle = 0.3;
  for (int i = 1; i < pop.N; ++i) {
    angle += rng.uniform(-0.25, 0.25) + (i == 6 ? 2.3 : 0.0);
    const double l = 0.5e-6 * rng.uniform(0.9, 1.1);
    pop.r(i, 0) = pop.r(i - 1, 0) + l * std::cos(angle);
    pop.r(i, 1) = pop.r(i - 1, 1) + l * std::sin(angle);
  }
  if (D == 3)
    for (int i = 0; i < pop.N; ++i) pop.r(i, 2) = rng.uniform(0.1e-6, 0.2e-6);
  pop.restricted.assign(static_cast<size_t>(pop.N), 0);
  return pop;
}

// The largest |i - j| over the particles i whose force differs from F0's (bits), -1 if none.
int farthest_change(const Positions& F0, const Positions& F, int j) {
  int far = -1;
  for (int i = 0; i < F0.rows(); ++i)
    for (int k = 0; k < F0.cols(); ++k)
      if (std::memcmp(&F0(i, k), &F(i, k), sizeof(double)) != 0) far = std::max(far, std::abs(i - j));
  return far;
}
}  // namespace

TEST_CASE("every law within cells reads exactly as far along its cell as its chain_reach(): moving particle j "
          "changes no force more than R particles away, and some force R away") {
  Rng rng(21);
  int checked = 0;
  for (const int D : {2, 3}) {
    for (const EngineKind engine : {EngineKind::Distributed, EngineKind::Rear}) {
      ModelParams m;  // Table 2.1 with the limiter on
      m.cell.engine = engine;
      if (D == 3) m.law_values[dim_key::dim] = 3;
      const Population pop = bent_cell(D, rng);
      for (const ForceLaw* law : force_laws()) {
        if (!law->needed(m)) continue;
        const std::unique_ptr<ForceTerm> term = law->make(m);
        if (!term || term->needs_grid() || term->chain_reach() < 0) continue;
        const std::string name = law->name();
        CAPTURE(name);
        CAPTURE(D);
        const int R = term->chain_reach();
        const auto forces = [&](const Positions& r) {
          BodyAxes axes;
          compute_body_axes(pop, r, 0, 1, axes, m.rules);
          const ForceContext ctx{pop, r, axes, nullptr, nullptr, nullptr};
          Positions F = Positions::Zero(r.rows(), r.cols());
          term->add(ctx, 0, 1, F);
          return F;
        };
        const Positions F0 = forces(pop.r);
        int farthest = -1;
        for (int j = 0; j < pop.N; ++j) {
          Positions r = pop.r;
          for (int k = 0; k < D; ++k) r(j, k) += 1e-8 * (k + 1);  // 10-30 nm
          const int far = farthest_change(F0, forces(r), j);
          CHECK(far <= R);
          farthest = std::max(farthest, far);
        }
        CHECK(farthest == R);  // the stated reach is the law's, not a loose bound
        ++checked;
      }
    }
  }
  CHECK(checked >= 10);  // springs, bends, limiter and an engine in 2D and 3D, the substratum in 3D
}

namespace {
// The myxo model with its within-cell split, as the run driver gives it to rosenbrock, with a
// block_reach() to state (-1: differences one column at a time) and a count of block_rhs calls.
struct CellSplitSystem final : OdeSystem {
  Model model;
  Population pop;
  int reach;
  long block_calls = 0;
  CellSplitSystem(const ModelParams& m, Population p, int reach_) : model(m), pop(std::move(p)), reach(reach_) {}
  void rhs(double, const Positions& y, Positions& f) override { model.velocity(pop, y, f); }
  int block_rows() const override { return pop.N; }
  bool block_rhs(const Positions& y, Positions& f) override {
    ++block_calls;
    return model.cell_velocity(pop, y, f);
  }
  int block_reach() const override { return reach; }
  bool add_block_coupling(const Positions& y, Eigen::MatrixXd& J) override { return model.add_cell_stiffness(pop, y, J); }
  void block_residual(const Positions& U, Positions& out) override { model.contact_residual(pop, U, out); }
  bool degenerate(const Positions& y) const override { return model.degenerate_geometry(pop, y); }
};
}  // namespace

TEST_CASE("rosenbrock's grouped differences: the trajectory of one column at a time bit for bit, with 21 instead "
          "of 41 within-cell evaluations per Jacobian; a reach stated too short changes it") {
  ModelParams m;  // Table 2.1: springs, bends, distributed engine, contacts, limiter
  m.domain.periodic = true;
  m.domain.side = 20e-6;
  Rng rng(8);
  const Population start = init::random(m.cell, 20, m.domain.side, false, rng);
  REQUIRE(Model(m).cell_reach() == 2);  // the bends and the limiter
  const auto run = [&](int reach, long& calls, long& jacobians) {
    CellSplitSystem sys(m, start, reach);
    Rosenbrock ros(2.5e-9, 0.999 * m.max_step(), m.solver.initial_step, m.solver.min_step, Rosenbrock::kJacobianMaxAge,
                   /*block_jacobian=*/true, /*block_coupling=*/true);
    Positions y = start.r;
    double t = 0;
    while (t < 20.0) ros.step(sys, t, y, 20.0 - t);
    calls = sys.block_calls;
    jacobians = ros.jacobian_evaluations();
    return y;
  };
  long calls_one = 0, jac_one = 0, calls_grouped = 0, jac_grouped = 0, calls_short = 0, jac_short = 0;
  const Positions one = run(-1, calls_one, jac_one);
  const Positions grouped = run(2, calls_grouped, jac_grouped);
  const Positions too_short = run(1, calls_short, jac_short);
  REQUIRE(jac_one >= 2);
  CHECK(jac_grouped == jac_one);
  CHECK(calls_one == 41 * jac_one);  // f(y), then +- each of the 20 coordinates
  CHECK(calls_grouped == 21 * jac_grouped);  // +- each coordinate of 5 groups of 2 particles
  CHECK(calls_short == 13 * jac_short);
  CHECK(std::memcmp(one.data(), grouped.data(), sizeof(double) * static_cast<size_t>(one.size())) == 0);
  // Stated reach 1 (the bends read 2): entries are lost, and the trajectory is not the same.
  CHECK((too_short - one).cwiseAbs().maxCoeff() > 0);
  MESSAGE("20 cells, 20 s: " << jac_one << " Jacobians, within-cell evaluations " << calls_one << " one column at a "
                             << "time, " << calls_grouped << " grouped");
}
