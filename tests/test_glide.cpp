// Single-cell gliding (thesis 2.3): a free distributed-engine cell glides straight at v_b.
#include <doctest/doctest.h>

#include "myxo/init.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::single_cell;

TEST_CASE("a free distributed-engine cell glides straight at v_b within 1% (rigid and flexible)") {
  for (double k_a : {1e-15, 1e-18}) {
    CAPTURE(k_a);
    ModelParams m = single_cell(k_a, EngineKind::Distributed);
    Simulation sim(m, init::straight(m.cell, 0.0, 0.3), 1, 1);
    sim.advance_to(10.0);  // let the offset relax
    const Eigen::Vector2d a = sim.population().r.row(0);
    sim.advance_to(70.0);
    const Eigen::Vector2d b = sim.population().r.row(0);
    const double speed = (b - a).norm() / 60.0;
    CHECK(speed == doctest::Approx(m.cell.v_b).epsilon(0.01));
    // straight: it keeps its heading (0.3 rad)
    const Eigen::Vector2d d = b - a;
    CHECK(std::atan2(d.y(), d.x()) == doctest::Approx(0.3).epsilon(1e-3));
  }
}
