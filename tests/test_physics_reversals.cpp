// Reversals (thesis 2.2): after an accepted step a cell reverses when t - t_LR > T_R, with
// T_R drawn from normal(8.8 min, 2.1 min), non-positive values redrawn (truncation at 0).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/reversals.hpp"
#include "myxo/simulation.hpp"

using namespace myxo;

namespace {
struct Stats {
  double mean = 0, sd = 0;
  long n = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  s.n = static_cast<long>(x.size());
  for (double v : x) s.mean += v;
  s.mean /= s.n;
  for (double v : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(s.sd / (s.n - 1));
  return s;
}
// Mean and sd of normal(mu, sigma) truncated to (0, inf).
void truncated_normal(double mu, double sigma, double& mean, double& sd) {
  const double a = -mu / sigma;
  const double phi = std::exp(-0.5 * a * a) / std::sqrt(2 * M_PI), Q = 0.5 * std::erfc(a / std::sqrt(2.0));
  const double lam = phi / Q;
  mean = mu + sigma * lam;
  sd = sigma * std::sqrt(1 + a * lam - lam * lam);
}
}  // namespace

TEST_CASE("Reversals::draw: 1e5 intervals follow normal(8.8, 2.1) min: mean and sd within 3 standard errors") {
  const ReversalParams p;  // thesis defaults
  const Reversals rev(p);
  Rng rng(51);
  std::vector<double> x(100000);
  for (double& v : x) v = rev.draw(rng);
  const Stats s = stats(x);
  MESSAGE("draw: mean " << s.mean / 60 << " min, sd " << s.sd / 60 << " min (n = " << s.n << ")");
  double mean, sd;
  truncated_normal(p.mean, p.sd, mean, sd);  // truncation at 0 is 4.2 sd away: ~ untruncated
  CHECK(std::abs(s.mean - mean) < 3 * sd / std::sqrt(s.n));
  CHECK(std::abs(s.sd - sd) < 3 * sd / std::sqrt(2.0 * s.n));
  for (double v : x) REQUIRE(v > 0);
}

TEST_CASE("Reversals::draw with sd >> mean: never non-positive, and truncated (redrawn), not clipped") {
  ReversalParams p;
  p.mean = 60;
  p.sd = 600;  // 10x the mean: about 46% of raw draws are negative
  const Reversals rev(p);
  Rng rng(52);
  std::vector<double> x(100000);
  long tiny = 0;
  for (double& v : x) {
    v = rev.draw(rng);
    REQUIRE(v > 0);
    tiny += v < 1e-3;
  }
  CHECK(tiny < 10);  // a clip at 0 (or at an epsilon) would pile ~46% of the mass there
  const Stats s = stats(x);
  double mean, sd;
  truncated_normal(p.mean, p.sd, mean, sd);
  MESSAGE("sd >> mean: sample mean " << s.mean << " s (truncated normal " << mean << "), sd " << s.sd << " (" << sd << ")");
  CHECK(std::abs(s.mean - mean) < 3 * sd / std::sqrt(s.n));
  CHECK(std::abs(s.sd - sd) < 3 * sd / std::sqrt(s.n));  // generous: the sd's SE of a skewed law is larger
}

// The explicit integrator's steps are limited by the linear springs' stiffness (~0.01 s, far
// below W/(4 v_b) = 1.875 s), so 3 h of 200 cells would take minutes. The statistics of T_R
// are tested on 1e5 draws above; here one integrated run checks the event rule with the
// reversal clock scaled down (mean 20 s, sd 4.8 s: the thesis's coefficient of variation).
TEST_CASE("integrated run, 10 non-interacting cells: reversal after the step with t - t_LR > T_R, "
          "overshoot <= one step, intervals follow normal(mean, sd)") {
  ModelParams m;
  m.contacts = m.bending_limiter = false;
  m.reversal.mean = 20.0;
  m.reversal.sd = 20.0 * 2.1 / 8.8;
  const int cells = 10;
  Rng irng(53);
  Population pop0 = init::random(m.cell, cells, m.domain.side, false, irng);
  Simulation sim(m, pop0, 54, 1);
  const Population& pop = sim.population();
  std::vector<double> tlr(pop.t_last_reversal), tr(pop.T_R);
  std::vector<int> ke(pop.ke), count(cells, 0);
  for (int c = 0; c < cells; ++c) {
    REQUIRE(tr[c] > 0);
    REQUIRE(tlr[c] <= 0);  // phases spread: t_LR in (-T_R, 0]
    REQUIRE(tlr[c] > -tr[c]);
  }
  const double hmax = m.max_step();
  CHECK(hmax == doctest::Approx(1.875));
  std::vector<double> intervals, overshoot;
  long bad_flip = 0;
  const double t_end = 500.0;
  while (sim.time() < t_end) {
    const double t0 = sim.time();
    sim.advance_to(t0 + 0.1);  // chunks of a few steps
    const double chunk = sim.time() - t0;
    for (int c = 0; c < cells; ++c) {
      if (pop.t_last_reversal[c] != tlr[c]) {
        const double dt = pop.t_last_reversal[c] - tlr[c];
        CHECK(dt > tr[c]);                        // strictly after T_R ...
        CHECK(dt - tr[c] <= hmax * (1 + 1e-12));  // ... by at most one (max) step
        CHECK(dt - tr[c] <= chunk * (1 + 1e-12)); // ... and within this chunk
        overshoot.push_back(dt - tr[c]);
        if (count[c]++ > 0) intervals.push_back(dt);  // the first one is measured from the random phase
        bad_flip += pop.ke[c] != -ke[c];
        CHECK(pop.t_last_reversal[c] <= sim.time());
        tlr[c] = pop.t_last_reversal[c];
        tr[c] = pop.T_R[c];
        ke[c] = pop.ke[c];
      } else {
        bad_flip += pop.ke[c] != ke[c];
      }
    }
  }
  CHECK(bad_flip == 0);  // k^e flips exactly when a reversal is recorded
  CHECK(static_cast<long>(sim.stats().reversals) == static_cast<long>(overshoot.size()));
  const Stats s = stats(intervals), o = stats(overshoot);
  MESSAGE("integrated: " << s.n << " intervals, mean " << s.mean << " s, sd " << s.sd << " s (expected "
                         << m.reversal.mean << ", " << m.reversal.sd << "); overshoot mean " << o.mean
                         << " s; accepted steps " << sim.stats().accepted << " in " << sim.time() << " s");
  CHECK(s.n > 150);
  CHECK(std::abs(s.mean - (m.reversal.mean + o.mean)) < 3 * m.reversal.sd / std::sqrt(s.n));
  CHECK(std::abs(s.sd - m.reversal.sd) < 3 * m.reversal.sd / std::sqrt(2.0 * s.n));
}

TEST_CASE("reversals disabled: no cell ever reverses") {
  ModelParams m;
  m.contacts = m.bending_limiter = false;
  m.reversal.enabled = false;
  m.reversal.mean = 5.0;  // would reverse several times in the run if enabled
  m.reversal.sd = 1.0;
  Rng irng(55);
  Population pop0 = init::random(m.cell, 5, m.domain.side, false, irng);
  const std::vector<int> ke0 = pop0.ke;
  Simulation sim(m, pop0, 56, 1);
  for (int c = 0; c < 5; ++c) CHECK(std::isinf(sim.population().T_R[c]));
  sim.advance_to(60.0);
  CHECK(sim.stats().reversals == 0);
  CHECK(sim.population().ke == ke0);
  Rng rng(57);
  CHECK(std::isinf(Reversals(m.reversal).draw(rng)));
}
