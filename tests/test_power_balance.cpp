// The overdamped power balance (myxo/power_balance.hpp, docs/NUMERICS.md): potential energies
// consistent with the forces, the quadrature's order, and the residual R small for accurate runs
// and large for inaccurate ones (a loose tolerance, explicit Euler, events ignored).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/model.hpp"
#include "myxo/power_balance.hpp"
#include "myxo/rng.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::single_cell;

namespace {

// A cell bent into an arc of total turn `turn` (rad), particle 0 at the origin, heading +x.
Population arc_cell(const CellParams& c, double turn) {
  Population p;
  p.resize(1, c.N);
  const double step = turn / (c.N - 2);
  double a = M_PI, x = 0, y = 0;  // particle 0 leads; the cell extends behind it, along -x
  for (int i = 0; i < c.N; ++i) {
    p.r(i, 0) = x;
    p.r(i, 1) = y;
    x += c.l0() * std::cos(a);
    y += c.l0() * std::sin(a);
    a += step;
  }
  return p;
}

PowerBalanceResult balance_of(const ModelParams& m, const Population& init, double t_end, uint64_t seed = 1) {
  Simulation sim(m, init, seed, 1);
  PowerBalance pb(m);
  sim.set_step_hook([&](const StepView& s) { pb.on_step(s); });
  sim.advance_to(t_end);
  return pb.result();
}

}  // namespace

TEST_CASE("quadrature: exact for cubics, 4th order on a non-uniform grid; trapezoid 2nd order") {
  Rng rng(3);
  std::vector<double> t{0.0};  // 10 intervals, spacings differing by up to 10x, on [0, 2]
  for (int i = 0; i < 10; ++i) t.push_back(t.back() + 0.2 + 1.8 * rng.uniform());
  for (double& x : t) x *= 2.0 / t.back();
  {
    std::vector<double> f;
    for (double x : t) f.push_back(1 - 2 * x + 3 * x * x - 0.7 * x * x * x);
    CHECK(PowerBalance::integrate(t, f) == doctest::Approx(2 - 4 + 8 - 0.7 * 4).epsilon(1e-13));
    CHECK(PowerBalance::integrate({0, 0.5, 2}, {1, 1.75, 7}) == doctest::Approx(20.0 / 3));  // 3 nodes: 1 + x + x^2
  }
  const double exact = 2.569364384361169;  // integral of exp(sin 3x) over [0, 2] (composite Simpson, 2e6 intervals)
  std::vector<double> err, err_trap;
  for (int level = 0; level < 5; ++level) {
    std::vector<double> f;
    for (double x : t) f.push_back(std::exp(std::sin(3 * x)));
    err.push_back(std::abs(PowerBalance::integrate(t, f) - exact));
    err_trap.push_back(std::abs(PowerBalance::integrate_trapezoid(t, f) - exact));
    MESSAGE((t.size() - 1) << " intervals: cubic error " << err.back() << ", trapezoid error " << err_trap.back());
    CHECK(err.back() < err_trap.back());
    if (level >= 2) {  // two bisections: 256 for 4th order, 16 for 2nd (single levels alternate 10x / 50x)
      CHECK(err[level - 2] / err[level] > 150);
      CHECK(err_trap[level - 2] / err_trap[level] > 14);
    }
    std::vector<double> finer;  // bisect every interval: the same spacing ratios, twice the nodes
    for (size_t i = 0; i + 1 < t.size(); ++i) {
      finer.push_back(t[i]);
      finer.push_back(0.5 * (t[i] + t[i + 1]));
    }
    finer.push_back(t.back());
    t = finer;
  }
}

TEST_CASE("potential energy: minus its finite-difference gradient is the conservative force") {
  const ModelParams m = single_cell(5e-18, EngineKind::Rear);
  const int N = m.cell.N;
  const double l0 = m.cell.l0();
  // Cell 0: a hairpin, five particles along +x, then a sharp left turn (2.4 rad at particle 4):
  // the bending limiter (|r_3 - r_5| < W) and intra-cell contacts act. Cell 1: straight, below
  // cell 0's first arm and overlapping it (centre lines 0.35 um apart < W): contacts between cells.
  Population p;
  p.resize(2, N);
  double a = 0, x = 0, y = 0;
  for (int i = 0; i < N; ++i) {
    p.r(i, 0) = x;
    p.r(i, 1) = y;
    if (i == 4) a += 2.4;
    else if (i > 4) a += 0.05;
    x += l0 * std::cos(a);
    y += l0 * std::sin(a);
  }
  for (int i = 0; i < N; ++i) {
    p.r(N + i, 0) = -1.3e-6 + i * l0 * 0.98;
    p.r(N + i, 1) = -0.35e-6 + 0.01e-6 * i;
  }
  Model model(m);
  Positions F, Fe;
  model.forces(p, p.r, F);
  model.engine_forces(p, p.r, Fe);
  const Positions Fc = F - Fe;
  const EnergyTerms e0 = model.potential_energy(p, p.r);
  MESSAGE("E: linear " << e0.of("LinearSpring") << " angular " << e0.of("AngularSpring") << " contact " << e0.of("SegmentContact") << " limiter "
                       << e0.of("BendingLimiter") << " J");
  CHECK(e0.of("LinearSpring") > 0);
  CHECK(e0.of("AngularSpring") > 0);
  CHECK(e0.of("SegmentContact") > 0);
  CHECK(e0.of("BendingLimiter") > 0);
  const double h = 1e-12;  // m
  double worst = 0, scale = 0;
  for (int row = 0; row < p.particles(); ++row)
    for (int k = 0; k < 2; ++k) {
      Positions rp = p.r, rm = p.r;
      rp(row, k) += h;
      rm(row, k) -= h;
      const double g = (model.potential_energy(p, rp).total() - model.potential_energy(p, rm).total()) / (2 * h);
      worst = std::max(worst, std::abs(-g - Fc(row, k)));
      scale = std::max(scale, std::abs(Fc(row, k)));
    }
  MESSAGE("max |F^c + grad E| = " << worst << " N, max |F^c| = " << scale << " N");
  CHECK(worst < 1e-5 * scale);
}

TEST_CASE("powers: P_dissipated >= 0 and P_engine - P_dissipated = -sum F^c.v") {
  ModelParams m = single_cell(5e-18, EngineKind::Rear);
  Population p = arc_cell(m.cell, 1.0);
  Model model(m);
  const Model::Power w = model.power(p, p.r);
  CHECK(w.dissipated > 0);
  CHECK(w.engine - w.dissipated == doctest::Approx(-w.conservative).epsilon(1e-9).scale(w.dissipated));
  // The conservative power is -dE/dt along v: a central difference of E along the velocity.
  Positions v;
  model.velocity(p, p.r, v);
  const double eps = 1e-4;  // s: moves particles by ~1e-11 m
  const Positions rp = p.r + eps * v, rm = p.r - eps * v;
  const double dEdt = (model.potential_energy(p, rp).total() - model.potential_energy(p, rm).total()) / (2 * eps);
  CHECK(w.conservative != 0);
  CHECK(w.conservative == doctest::Approx(-dEdt).epsilon(1e-4));
}

TEST_CASE("known answer: a bent flexible cell relaxes while gliding; integral (P_e - P_d) = E(T) - E(0)") {
  ModelParams m = single_cell(2e-17, EngineKind::Distributed);  // k^a of Movie 2.7: resolved by dopri5's steps
  m.solver.atol = 2.5e-13;
  const PowerBalanceResult r = balance_of(m, arc_cell(m.cell, 0.6), 5.0);
  MESSAGE("E(0) = " << r.energy_start << " J, E(T) = " << r.energy_end << " J, integral (P_e - P_d) = " << r.balance
                    << " J, integral P_d = " << r.dissipated << " J, R = " << r.residual() << " J, R rel = "
                    << r.relative() << ", quadrature rel = " << r.quadrature_relative());
  CHECK(r.energy_end < 0.8 * r.energy_start);
  CHECK(r.balance == doctest::Approx(r.energy_end - r.energy_start).epsilon(1e-3));
  CHECK(std::abs(r.relative()) < 2e-6);
}

TEST_CASE("free straight gliding cell: R ~ 0 when tight; dopri5's stability-limited steps make it large when loose") {
  ModelParams m = single_cell(1e-15, EngineKind::Distributed);
  m.solver.atol = 2.5e-13;
  const Population init = init::straight(m.cell, 0.0, 0.3);
  const PowerBalanceResult tight = balance_of(m, init, 10.0);
  m.solver.atol = 2.5e-10;
  const PowerBalanceResult loose = balance_of(m, init, 10.0);
  MESSAGE("R rel: " << tight.relative() << " at atol 2.5e-13, " << loose.relative() << " at 2.5e-10 (E(T) = "
                    << loose.energy_end << " J)");
  CHECK(std::abs(tight.relative()) < 1e-5);
  CHECK(std::abs(loose.relative()) > 1e-2);
}

TEST_CASE("the quadrature converges when the steps resolve the dynamics (max_step 4 ms -> 1 ms)") {
  ModelParams m = single_cell(5e-18, EngineKind::Rear);
  m.solver.atol = 2.5e-13;
  double R[2];
  int k = 0;
  for (double ms : {4e-3, 1e-3}) {
    m.solver.max_step = ms;
    const PowerBalanceResult r = balance_of(m, init::straight(m.cell, 0.1, 0.0), 5.0);
    MESSAGE("max_step " << ms << " s: R rel = " << r.relative() << ", |cubic - trapezoid| rel = " << r.quadrature_relative());
    R[k++] = std::abs(r.relative());
  }
  CHECK(R[1] < R[0] / 30);  // 256 for 4th order; stiff transients at the start of the run reduce it
}

TEST_CASE("deliberately wrong integration: explicit Euler vs RK4 on the same nodes (h = 1 ms)") {
  const ModelParams m = single_cell(5e-18, EngineKind::Rear);
  double R[2][2];
  for (int rk4 : {0, 1})
    for (int level = 0; level < 2; ++level) {
      const double h = level == 0 ? 2e-3 : 1e-3;
      Population pop = init::straight(m.cell, 0.1, 0.0);
      Model model(m);
      PowerBalance pb(m);
      Positions k1, k2, k3, k4, r0;
      const int steps = static_cast<int>(std::lround(5.0 / h));
      for (int n = 0; n < steps; ++n) {
        r0 = pop.r;
        model.velocity(pop, r0, k1);
        if (rk4) {
          model.velocity(pop, r0 + 0.5 * h * k1, k2);
          model.velocity(pop, r0 + 0.5 * h * k2, k3);
          model.velocity(pop, r0 + h * k3, k4);
          pop.r = r0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        } else {
          pop.r = r0 + h * k1;
        }
        pb.on_step(StepView{n * h, (n + 1) * h, r0, pop.r, pop, n > 0});
      }
      R[rk4][level] = pb.result().relative();
      MESSAGE(std::string(rk4 ? "RK4" : "Euler") << ", h = " << h << " s: R rel = " << R[rk4][level]);
    }
  CHECK(std::abs(R[0][1]) > 100 * std::abs(R[1][1]));
  CHECK(R[0][0] / R[0][1] == doctest::Approx(2).epsilon(0.2));  // Euler: first order
}

TEST_CASE("reversals: the balance is taken piecewise; integrating across the switch is wrong") {
  ModelParams m = single_cell(5e-18, EngineKind::Rear);
  m.reversal.enabled = true;
  m.reversal.mean = 3;  // s: several reversals in 20 s
  m.reversal.sd = 0.5;
  m.solver.integrator = "rosenbrock";
  m.solver.atol = 2.5e-12;
  double R[2];
  for (int wrong : {0, 1}) {
    Simulation sim(m, init::straight(m.cell, 0.1, 0.0), 1, 1);
    PowerBalance pb(m);
    sim.set_step_hook([&](const StepView& s) {
      pb.on_step(wrong ? StepView{s.t0, s.t1, s.r0, s.r1, s.pop, true} : s);  // wrong: ignore the events
    });
    sim.advance_to(20);
    const PowerBalanceResult r = pb.result();
    MESSAGE(std::string(wrong ? "across events" : "piecewise") << ": R rel = " << r.relative() << ", " << sim.stats().reversals
                                                     << " reversals, " << r.pieces << " pieces");
    CHECK(sim.stats().reversals >= 4);
    CHECK(r.pieces == (wrong ? 1 : sim.stats().reversals + 1));
    R[wrong] = std::abs(r.relative());
  }
  CHECK(R[0] < 1e-3);
  CHECK(R[1] > 100 * R[0]);
}

TEST_CASE("flailing rear-engine cell (k^a = 5e-18): R small at a tight atol, large at a loose one") {
  const ModelParams base = single_cell(5e-18, EngineKind::Rear);
  const Population init = init::straight(base.cell, 0.1, 0.0);
  for (const char* integ : {"dopri5", "rosenbrock"}) {
    double R[2];
    int k = 0;
    for (double atol : {2.5e-9, 2.5e-12}) {
      ModelParams m = base;
      m.solver.integrator = integ;
      m.solver.atol = atol;
      const PowerBalanceResult r = balance_of(m, init, 10.0);
      MESSAGE(std::string(integ) << " atol " << atol << ": R rel = " << r.relative() << ", |cubic - trapezoid| rel "
                    << r.quadrature_relative() << ", " << r.nodes << " nodes");
      R[k++] = std::abs(r.relative());
    }
    CHECK(R[1] < 1e-3);
    // The loose run's residual is large, and 100x the tight one's: the diagnostic sees the error
    // (rosenbrock at 2.5e-9: 0.0966 with the predictive step controller).
    CHECK(R[0] > 0.05);
    CHECK(R[0] > 100 * R[1]);
  }
}
