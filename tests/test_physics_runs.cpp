// Whole-run properties: periodic boundary invariance, determinism (seed, threads), and the
// Dormand-Prince integrator on a linear test equation.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "myxo/dopri5.hpp"
#include "myxo/init.hpp"
#include "myxo/simulation.hpp"

using namespace myxo;

namespace {
double angle_at(const Positions& r, int i) {
  const Eigen::Vector2d l1 = r.row(i + 1) - r.row(i), l2 = r.row(i + 2) - r.row(i + 1);
  return std::atan2(l1.x() * l2.y() - l1.y() * l2.x(), l1.dot(l2));
}
}  // namespace

TEST_CASE("a cell gliding across the periodic boundary of a 20 um box keeps its shape (same as open plane)") {
  for (EngineKind engine : {EngineKind::Distributed, EngineKind::Rear}) {
    ModelParams m;
    m.cell.engine = engine;
    m.cell.k_a = 1e-17;  // flexible enough that shape matters
    m.reversal.enabled = false;
    m.domain.side = 20e-6;
    Population pop0 = init::straight(m.cell, 0.01, 0.4);
    pop0.r.rowwise() += Eigen::RowVector2d(19.0e-6, 19.3e-6);  // leading particle near the corner
    ModelParams open = m;
    open.domain.periodic = false;
    Simulation sp(m, pop0, 1, 1), so(open, pop0, 1, 1);
    sp.advance_to(60.0);  // 4 um of gliding: the lead crosses both x = 20 um and y = 20 um
    so.advance_to(60.0);
    const Positions &rp = sp.population().r, &ro = so.population().r;
    const double box = m.domain.side;
    REQUIRE(ro(0, 0) > box);  // the open-plane cell did leave the box ...
    REQUIRE(ro(0, 1) > box);
    CHECK(rp(0, 0) < box);  // ... and the periodic one was wrapped
    CHECK(rp(0, 1) < box);
    for (int i = 0; i + 1 < m.cell.N; ++i) {
      const double lp = (rp.row(i + 1) - rp.row(i)).norm(), lo = (ro.row(i + 1) - ro.row(i)).norm();
      CHECK(lp == doctest::Approx(lo).epsilon(1e-9));
    }
    for (int i = 0; i + 2 < m.cell.N; ++i)
      CHECK(std::abs(angle_at(rp, i) - angle_at(ro, i)) <= 1e-9);  // rad; the angles are ~1e-5 rad, so relative is ill-posed
    for (int p = 0; p < m.cell.N; ++p)
      for (int d = 0; d < 2; ++d) {
        const double diff = rp(p, d) - ro(p, d);
        CHECK(std::abs(diff - std::nearbyint(diff / box) * box) <= 1e-9 * box);
      }
  }
}

namespace {
Positions run60(int threads, uint64_t seed, long* reversals = nullptr) {
  ModelParams m;
  m.domain.side = 20e-6;  // 60 cells: ~37% area coverage, plenty of contacts
  // Reversal clock scaled down (mean 20 s) so that 3 s of run (shortened from 20 s for the
  // test budget: ~2 ms per step of 60 cells, and 2 OpenMP threads on a loaded 2-core machine
  // run 10-20x slower than 1) contains several reversals.
  m.reversal.mean = 20.0;
  m.reversal.sd = 5.0;
  Rng rng(61);
  Population pop0 = init::random(m.cell, 60, m.domain.side, false, rng);
  Simulation sim(m, pop0, seed, threads);
  sim.advance_to(3.0);
  if (reversals) *reversals = sim.stats().reversals;
  MESSAGE("60-cell run, " << threads << " thread(s): " << sim.stats().accepted << " accepted, " << sim.stats().rejected
                          << " rejected steps, " << sim.stats().wall_seconds << " s wall");
  return sim.population().r;
}
bool same_bits(const Positions& a, const Positions& b) {
  return a.rows() == b.rows() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}
}  // namespace

TEST_CASE("determinism: same parameters, population, seed and threads give bit-identical runs; 1 == 2 threads") {
  long rev = 0;
  const Positions a1 = run60(1, 7, &rev), b1 = run60(1, 7);
  const Positions a2 = run60(2, 7), b2 = run60(2, 7);
  MESSAGE("reversals in 3 s: " << rev);
  CHECK(rev > 0);  // the event path is exercised
  CHECK(same_bits(a1, b1));
  CHECK(same_bits(a2, b2));
  CHECK(same_bits(a1, a2));
  // and the seed matters (the reversal clocks differ)
  CHECK_FALSE(same_bits(a1, run60(1, 8)));
}

namespace {
struct Decay final : OdeSystem {
  long calls = 0;
  double rate = 1.0;
  void rhs(double, const Positions& y, Positions& dydt) override {
    ++calls;
    dydt = -rate * y;
  }
};
}  // namespace

TEST_CASE("dopri5 on dy/dt = -y: error proportional to tolerance, FSAL evaluation count") {
  double errs[2];
  const double tols[2] = {1e-6, 1e-9};
  for (int k = 0; k < 2; ++k) {
    Decay sys;
    Dopri5 integ(tols[k], 1.0, 1e-3, 1e-12);
    Positions y(3, 2);
    y << 1, 2, 3, 4, -5, 6;
    const Positions y0 = y;
    double t = 0;
    const double T = 5;
    while (t < T) integ.step(sys, t, y, T - t);
    CHECK(t == doctest::Approx(T).epsilon(1e-14));
    const double err = (y - y0 * std::exp(-t)).cwiseAbs().maxCoeff();
    errs[k] = err;
    const StepStats& st = integ.stats();
    MESSAGE("atol " << tols[k] << ": error " << err << ", accepted " << st.accepted << ", rejected " << st.rejected
                    << ", rhs " << st.rhs_evaluations);
    CHECK(err <= 10 * tols[k]);
    CHECK(st.rhs_evaluations == 6 * (st.accepted + st.rejected) + 1);
    CHECK(sys.calls == st.rhs_evaluations);
    // reset() forgets the FSAL derivative: exactly one extra evaluation
    integ.reset();
    integ.step(sys, t, y, 1.0);
    CHECK(integ.stats().rhs_evaluations == 6 * (integ.stats().accepted + integ.stats().rejected) + 2);
  }
  // error proportional to tolerance: 1000x tighter tolerance, 1000x smaller error (within 10x)
  CHECK(errs[0] / errs[1] > 100);
  CHECK(errs[0] / errs[1] < 1e4);
}

TEST_CASE("dopri5 rejects a too-large first step and still counts 6 evaluations per attempt + 1") {
  Decay sys;
  sys.rate = 50.0;
  Dopri5 integ(1e-8, 1.0, 1.0, 1e-12);  // first try h = 1 s on a 0.02 s time scale
  Positions y = Positions::Constant(2, 2, 1.0);
  double t = 0;
  while (t < 1.0) integ.step(sys, t, y, 1.0 - t);
  const StepStats& st = integ.stats();
  CHECK(st.rejected > 0);
  CHECK(st.rhs_evaluations == 6 * (st.accepted + st.rejected) + 1);
  CHECK((y.array() - std::exp(-50.0)).abs().maxCoeff() <= 10 * 1e-8);
  CHECK_THROWS_AS(make_integrator(SolverParams{"nope"}, 1.0), std::invalid_argument);
}
