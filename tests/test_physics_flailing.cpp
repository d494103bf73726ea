// Rear-engine flailing (thesis 2.3, Fig 2.A.1A): a rear-powered cell moves straight only when
// its bending stiffness is above B_f = 2e-23 J m (F^e = 100 pN). Flailing is detected as in
// the thesis: the trailing particle travels farther than the leading one, s_t/s_l > 1.05.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>

#include "myxo/calibration.hpp"
#include "myxo/init.hpp"
#include "myxo/simulation.hpp"

using namespace myxo;

namespace {

struct Paths {
  double s_lead = 0, s_trail = 0;
  Eigen::Vector2d lead_start, lead_end;
};

// One rear-engine cell, started straight with the trailing particle offset by 1% of W,
// open plane, no reversals; path lengths summed over 1 s outputs.
Paths run(double k_a, double duration) {
  ModelParams m;
  m.cell.k_a = k_a;
  m.cell.engine = EngineKind::Rear;
  m.cell.F_e = 100e-12;
  m.domain.periodic = false;
  m.reversal.enabled = false;
  m.solver.integrator = "dopri5";
  m.solver.atol = 2.5e-10;
  Simulation sim(m, init::straight(m.cell, 0.01, 0.0), 1, 1);
  const Population& pop = sim.population();
  const int lead = pop.lead(0), trail = pop.trail(0);
  Paths p;
  Eigen::Vector2d pl = pop.r.row(lead), pt = pop.r.row(trail);
  p.lead_start = pl;
  for (int k = 1; k <= static_cast<int>(duration); ++k) {
    sim.advance_to(k);
    const Eigen::Vector2d l = pop.r.row(lead), t = pop.r.row(trail);
    p.s_lead += (l - pl).norm();
    p.s_trail += (t - pt).norm();
    pl = l;
    pt = t;
  }
  p.lead_end = pl;
  return p;
}

}  // namespace

TEST_CASE("rear engine, B = 6e-22 J m (k^a = 1e-15) >> B_f: no flailing, s_t/s_l < 1.05, straight path") {
  const Paths p = run(1e-15, 1000);
  const double ratio = p.s_trail / p.s_lead;
  MESSAGE("k_a = 1e-15: s_l = " << p.s_lead * 1e6 << " um, s_t = " << p.s_trail * 1e6 << " um, s_t/s_l = " << ratio);
  CHECK(ratio < 1.05);
  // straight: end-to-end displacement of the leading particle is its path length (1%),
  // along the initial heading -x... (particle 0 leads, the cell extends along -x behind it: heading +x)
  CHECK((p.lead_end - p.lead_start).norm() == doctest::Approx(p.s_lead).epsilon(0.01));
  // and at about v_b (the rear engine pushes the whole cell: F^e / (N zeta_t) = v_b), within 5%
  CHECK(p.s_lead / 1000 == doctest::Approx(CellParams{}.v_b).epsilon(0.05));
}

TEST_CASE("rear engine, B = 3e-24 J m (k^a = 5e-18) << B_f: flailing, s_t/s_l > 1.05") {
  const Paths p = run(5e-18, 1000);
  const double ratio = p.s_trail / p.s_lead;
  MESSAGE("k_a = 5e-18: s_l = " << p.s_lead * 1e6 << " um, s_t = " << p.s_trail * 1e6 << " um, s_t/s_l = " << ratio);
  CHECK(ratio > 1.05);
}

// The s_t/s_l table across B (thesis Fig 2.A.1A); slow, run with --no-skip.
TEST_CASE("rear engine flailing table s_t/s_l(B)" * doctest::skip()) {
  const CellParams cell;
  for (double ka : {1e-18, 2e-18, 5e-18, 1e-17, 2e-17, 3e-17, 5e-17, 1e-16, 1e-15}) {
    const double B = calibrate_bending(cell, ka).B;
    const Paths p = run(ka, 1000);
    MESSAGE("k_a = " << ka << "  B = " << B << "  s_l = " << p.s_lead * 1e6 << " um  s_t = " << p.s_trail * 1e6
                     << " um  s_t/s_l = " << p.s_trail / p.s_lead);
  }
}
