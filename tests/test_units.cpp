#include <doctest/doctest.h>

#include "myxo/params.hpp"
#include "myxo/units.hpp"

using namespace myxo;

TEST_CASE("units: user units convert to SI") {
  CHECK(units::um_per_min == doctest::Approx(1e-6 / 60.0));
  CHECK(units::to_um(2.5e-6) == doctest::Approx(2.5));
}

TEST_CASE("params: drag from engine force and gliding speed (thesis 2.2)") {
  CellParams c;
  // zeta^t = (F^e/N)/v_b = 10 pN / (4 um/min)
  CHECK(c.zeta_t() == doctest::Approx(10e-12 / (4e-6 / 60.0)));
  CHECK(c.zeta_n() == doctest::Approx(2 * c.zeta_t()));
  CHECK(c.l0() == doctest::Approx(0.5e-6));
  ModelParams m;
  CHECK(m.max_step() == doctest::Approx(0.5e-6 / (4 * 4e-6 / 60.0)));  // W/(4 v_b) = 1.875 s
}
