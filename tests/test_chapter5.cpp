// Chapter 5 beyond the guiding forces (test_guiding.cpp): reversal suppression during a head-to-tail
// interaction (thesis 5.3, docs/MODEL.md D30) and the shipped Movie 5.x scenarios.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "myxo/laws/guiding.hpp"
#include "myxo/reversals.hpp"
#include "myxo/scenario.hpp"
#include "myxo/simulation.hpp"

using namespace myxo;

namespace {

// Two straight cells heading +x (k^e = +1): the follower's head (particle 0) `gap` beyond W behind
// the leader's tail (its particle N-1).
Population follower_and_leader(const CellParams& c, double gap) {
  Population p;
  p.resize(2, c.N);
  const double l0 = c.l0();
  for (int i = 0; i < c.N; ++i) {
    p.r.row(i) = Eigen::RowVector2d(-i * l0, 0);
    p.r.row(c.N + i) = Eigen::RowVector2d(c.W + gap + (c.N - 1 - i) * l0, 0);
  }
  return p;
}

ModelParams suppressing(bool on = true) {
  ModelParams m;
  m.domain.periodic = false;
  m.law_values[reversal_suppression_key] = on ? 1 : 0;
  return m;
}

}  // namespace

TEST_CASE("reversal suppression: a follower held past its T_R does not reverse; it reverses T_R after release (D30)") {
  const ModelParams m = suppressing();
  const Reversals rev(m);
  REQUIRE(rev.suppression());
  Rng rng(1);
  Population p = follower_and_leader(m.cell, 0.1e-6);  // the follower's head 0.1 um from the tail
  const double T = 60;
  p.T_R = {T, 1e9};  // the leader never comes due
  p.t_last_reversal = {0, 0};
  CHECK(rev.apply(p, 100, rng) == 0);  // 100 s > T_R: held
  CHECK(p.ke[0] == 1);
  CHECK(p.t_last_reversal[0] == 100);  // its clock restarted
  CHECK(rev.apply(p, 150, rng) == 0);
  CHECK(p.t_last_reversal[0] == 150);
  // Touching (d = W) and overlapping count as held too: the steady follower of case (b) sits there.
  for (double gap : {0.0, -0.05e-6}) {
    Population q = follower_and_leader(m.cell, gap);
    q.T_R = {T, 1e9};
    q.t_last_reversal = {0, 0};
    CHECK(rev.apply(q, 100, rng) == 0);
  }
  // Release: the leader glides away (2 um gap). The clock runs from the last held step.
  for (int i = m.cell.N; i < 2 * m.cell.N; ++i) p.r(i, 0) += 2e-6;
  CHECK(rev.apply(p, 150 + T - 1, rng) == 0);
  CHECK(p.ke[0] == 1);
  CHECK(rev.apply(p, 150 + T + 1, rng) == 1);
  CHECK(p.ke[0] == -1);
  CHECK(p.t_last_reversal[0] == 150 + T + 1);
  // The leader (tail engaged, head free) is not held; nor is a head facing a head.
  Population h = follower_and_leader(m.cell, 0.1e-6);
  h.T_R = {T, T};
  h.t_last_reversal = {0, 0};
  h.ke[1] = -1;  // the leader's pole near the follower is now its head: head to head
  CHECK(rev.apply(h, 100, rng) == 2);
  // Without the key the held follower reverses on time.
  const Reversals plain(suppressing(false));
  CHECK_FALSE(plain.suppression());
  Population f = follower_and_leader(m.cell, 0.1e-6);
  f.T_R = {T, 1e9};
  f.t_last_reversal = {0, 0};
  CHECK(plain.apply(f, 100, rng) == 1);
  CHECK(f.ke[0] == -1);
}

TEST_CASE("reversal suppression in a run: a closed periodic chain of actively following cells never reverses") {
  // Four straight cells head to tail along x in a periodic box exactly four periods long, so every
  // head is 0.1 um behind a tail (the last cell's through the boundary). T_R = 1 min: over 5 min
  // each cell would reverse about 5 times; held, none does, and the chain speeds up (5.3: "whole
  // streams move with a speed larger than the equilibrium speed").
  const CellParams c;
  const double gap = 0.1e-6, period = (c.N - 1) * c.l0() + c.W + gap;
  for (bool on : {true, false}) {
    CAPTURE(on);
    ModelParams m;
    m.domain.periodic = true;
    m.domain.side = 4 * period;
    m.rules = Rules::Chapter3;
    m.bending_limiter = false;
    m.cell.k_c = 1e-2;  // 5.2, low density
    m.reversal.mean = 60;
    m.reversal.sd = 12;
    m.law_values[guiding_key::active] = 1;
    m.law_values[reversal_suppression_key] = on ? 1 : 0;
    Population p;
    p.resize(4, c.N);
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < c.N; ++i) p.r.row(k * c.N + i) = Eigen::RowVector2d((k + 1) * period - c.W / 2 - i * c.l0(), 0.5 * m.domain.side);
    Simulation sim(m, p, 7, 1);
    sim.advance_to(300);
    if (on) {
      CHECK(sim.stats().reversals == 0);
      Positions v;
      Model(m).velocity(sim.population(), sim.population().r, v);
      // Each head pulled by k^g (d - W): the chain glides at (F^e + k^g (d - W))/F^e v_b.
      const Positions& r = sim.population().r;
      double d = r(2 * c.N - 1, 0) - r(0, 0);  // cell 1's tail ahead of cell 0's head
      d -= m.domain.side * std::round(d / m.domain.side);
      const double pull = 200e-12 / 0.25e-6 * (d - c.W);
      MESSAGE("held chain: mean v_x " << v.col(0).mean() / c.v_b << " v_b after 5 min, gap " << (d - c.W) * 1e6
                                      << " um, predicted " << (c.F_e + pull) / c.F_e);
      CHECK(d - c.W > 0);
      CHECK(v.col(0).mean() == doctest::Approx((c.F_e + pull) / c.F_e * c.v_b).epsilon(1e-3));
      CHECK(v.col(0).mean() > 1.2 * c.v_b);
    } else {
      MESSAGE("free chain: " << sim.stats().reversals << " reversals in 5 min");
      CHECK(sim.stats().reversals >= 12);
    }
  }
}
