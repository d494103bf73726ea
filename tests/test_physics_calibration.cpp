// Bending stiffness calibration (thesis 2.2 "Analysis of results", Appendix 2.B).
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "myxo/calibration.hpp"

using namespace myxo;

namespace {
// Analytic cantilever of the discrete chain. Particles 0 and 1 are clamped, a small
// normal load F acts on particle N-1. Joint j (particle j, j = 1..N-2) carries the
// bending moment F (N-1-j) l0 (lever arm to the tip), so its angle is
// alpha_j = F (N-1-j) l0 / k^a, and the tip deflection is the sum of each joint's
// rotation times its lever arm: dz = sum_j alpha_j (N-1-j) l0 = F l0^2/k^a sum_{m=1}^{N-2} m^2.
// The procedure defines B = (F/dz) (L-W)^3/3 with L-W = (N-1) l0, hence
//   B = k^a l0 (N-1)^3 / (3 sum_{m=1}^{N-2} m^2)     (= 0.5956 um * k^a for N = 10).
double analytic_B(const CellParams& c, double k_a) {
  double S = 0;
  for (int m = 1; m <= c.N - 2; ++m) S += double(m) * m;
  return k_a * c.l0() * std::pow(c.N - 1, 3) / (3 * S);
}
}  // namespace

TEST_CASE("calibrate_bending: k^a = 1e-15 N m gives B = 6.1e-22 J m (thesis 2.B) within 5%") {
  const CellParams cell;
  const CantileverResult r = calibrate_bending(cell, 1e-15);
  MESSAGE("k_a = 1e-15: B = " << r.B << " J m, tip force " << r.force << " N, deflection " << r.deflection << " m");
  CHECK(r.B == doctest::Approx(6.1e-22).epsilon(0.05));
  // small-deflection regime: tip deflection well below a segment length
  CHECK(r.deflection > 0);
  CHECK(r.deflection < 1e-2 * cell.l0());
}

TEST_CASE("calibrate_bending is linear in k^a (B/k^a constant within 1%) and matches the analytic chain (1e-6)") {
  const CellParams cell;
  const double ref = calibrate_bending(cell, 1e-15).B / 1e-15;
  for (double ka : {1e-18, 1e-17, 1e-16, 1e-15}) {
    CAPTURE(ka);
    const double B = calibrate_bending(cell, ka).B;
    MESSAGE("k_a = " << ka << ": B = " << B << " J m (analytic " << analytic_B(cell, ka) << ")");
    CHECK(B / ka == doctest::Approx(ref).epsilon(0.01));
    CHECK(B == doctest::Approx(analytic_B(cell, ka)).epsilon(1e-6));
  }
  // Thesis 2.B lists B = 7.0e-25 J m for k^a = 1e-18; the linear cantilever procedure gives
  // 5.96e-25 (the same B/k^a as at 1e-15). Recorded here as measured, not tuned to the thesis.
  CHECK(calibrate_bending(cell, 1e-18).B == doctest::Approx(5.956e-25).epsilon(0.01));
  // the inverse
  CHECK(angular_stiffness_for_bending(cell, 2e-23) == doctest::Approx(2e-23 / ref).epsilon(1e-9));
}

TEST_CASE("calibrate_bending rejects a cell that cannot bend and a non-positive k^a") {
  CellParams two;
  two.N = 2;
  CHECK_THROWS_AS(calibrate_bending(two, 1e-15), std::invalid_argument);
  CHECK_THROWS_AS(calibrate_bending(CellParams{}, 0.0), std::invalid_argument);
  // No span (L = W): refused before the Newton iterations, which used to run 20 steps of NaN
  // (16 s under ASan for N = 98, found by fuzz_scenario) and only then "did not deflect".
  CellParams flat;
  flat.N = 98;
  flat.L = flat.W;
  CHECK_THROWS_WITH_AS(calibrate_bending(flat, 1e-15), doctest::Contains("length > width"), std::runtime_error);
}
