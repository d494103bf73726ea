// Stability suite (issue 4, item 4): harsh parameters and degenerate configurations, each run
// through the Simulation with both integrators, checked after every accepted step:
//   * no non-finite coordinate,
//   * no linear spring stretched by more than 5% of l0,
//   * no contact deeper than W/2 (segments of different cells closer than W/2). With the driver's
//     W/4 bound on any particle's displacement per step, every point of a segment moves by at most
//     W/4, two segments by at most W/2 relative to each other; going from W/2 on one side of a
//     segment to W/2 on its other side takes a relative move of W, so no segment can pass through
//     another between two checks unseen: this also checks that no cell passes through another.
// A configuration that starts deeper than W/2 (placed overlapping, coincident) must come out of
// it within `settle` and stay out. Plus: accepted error estimates are finite (both integrators),
// and an unstable run stops with a message naming the time, the cell and the force term.
//
// FAST: CI runs everything twice (Release and ASan+UBSan) on 2 cores; the file takes ~2 s in
// Release. Simulated times are 0.5-8 s, not the thesis's minutes: enough for the collisions to
// happen (the cells touch within ~2 s) and for the overlaps to come apart (< 0.1 s).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/dopri5.hpp"
#include "myxo/h5md.hpp"
#include "myxo/init.hpp"
#include "myxo/model.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/rosenbrock.hpp"
#include "myxo/scenario.hpp"
#include "myxo/segment.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::open_plane;

namespace {

const char* const kIntegrators[] = {"dopri5", "rosenbrock"};

// A straight cell of cell.N particles: particle 0 at `head`, the others behind it along -angle
// (with k^e = +1 it glides along `angle`).
void put_cell(Population& pop, int c, const CellParams& cell, Eigen::Vector2d head, double angle) {
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
  for (int i = 0; i < pop.N; ++i) pop.r.row(c * pop.N + i) = head - i * cell.l0() * u;
  pop.ke[c] = 1;
}

Population cells(int n, const CellParams& cell) {
  Population pop;
  pop.resize(n, cell.N);
  return pop;
}

// Cell 1 glides at `angle` towards the middle of cell 0 (along +x from the origin backwards),
// its leading particle `gap` (m) from cell 0's axis.
Population collision(const CellParams& cell, double angle, double gap) {
  Population pop = cells(2, cell);
  put_cell(pop, 0, cell, {0, 0}, 0.0);
  const double mid = -0.5 * (cell.N - 1) * cell.l0();
  // Leading particle below the middle of cell 0, `gap` away, heading up-and-along at `angle`.
  put_cell(pop, 1, cell, Eigen::Vector2d(mid, 0) - gap * Eigen::Vector2d(0, 1), angle);
  return pop;
}

struct Watch {
  double max_stretch = 0;                                       // max (l - l0)/l0
  double min_other = std::numeric_limits<double>::infinity();   // closest segments of different cells
  double min_other_after_settle = std::numeric_limits<double>::infinity();
  bool finite = true;
  long steps = 0;
  double t_first_bad_stretch = -1, t_first_deep = -1;
  double min_spring_end = std::numeric_limits<double>::infinity();  // shortest spring at the end, / l0
  std::string error;  // the run stopped: IntegrationError's message
};

// Closest distance between segments of different cells (brute force: few cells).
double min_between_cells(const Population& pop) {
  const int N = pop.N;
  double best = std::numeric_limits<double>::infinity();
  for (int c = 0; c < pop.cells(); ++c)
    for (int q = c + 1; q < pop.cells(); ++q)
      for (int i = 0; i + 1 < N; ++i)
        for (int j = 0; j + 1 < N; ++j) {
          const int a = c * N + i, b = q * N + j;
          const ClosestPoints cp = closest_points(pop.r.row(a), pop.r.row(a + 1), pop.r.row(b), pop.r.row(b + 1));
          best = std::min(best, std::sqrt(cp.dist2));
        }
  return best;
}

double max_stretch(const Population& pop, double l0) {
  double worst = 0;
  for (int c = 0; c < pop.cells(); ++c)
    for (int i = 0; i + 1 < pop.N; ++i) {
      const int a = c * pop.N + i;
      worst = std::max(worst, (pop.r.row(a + 1) - pop.r.row(a)).norm() / l0 - 1);
    }
  return worst;
}

// Runs to t_end, checking after every accepted step. settle: time by which an initial overlap
// deeper than W/2 must have come apart (0: never allowed).
Watch run_case(const ModelParams& m, const Population& start, double t_end, double settle = 0) {
  Watch w;
  Simulation sim(m, start, 1, 1);
  const double W = m.cell.W, l0 = m.cell.l0();
  auto check = [&](double t) {
    const Population& pop = sim.population();
    ++w.steps;
    if (!pop.r.allFinite()) {
      w.finite = false;
      return;
    }
    const double st = max_stretch(pop, l0);
    if (st > 0.05 && w.t_first_bad_stretch < 0) w.t_first_bad_stretch = t;
    w.max_stretch = std::max(w.max_stretch, st);
    if (start.cells() > 1) {
      const double d = min_between_cells(pop);
      w.min_other = std::min(w.min_other, d);
      if (t >= settle) {
        w.min_other_after_settle = std::min(w.min_other_after_settle, d);
        if (d < 0.5 * W && w.t_first_deep < 0) w.t_first_deep = t;
      }
    }
  };
  try {
    sim.advance_to(t_end, check);
  } catch (const IntegrationError& e) {
    w.error = e.what();
  }
  const Population& pop = sim.population();
  for (int c = 0; c < pop.cells(); ++c)
    for (int i = 0; i + 1 < pop.N; ++i)
      w.min_spring_end = std::min(w.min_spring_end, (pop.r.row(c * pop.N + i + 1) - pop.r.row(c * pop.N + i)).norm() / l0);
  return w;
}

void require_stable(const Watch& w, const CellParams& cell) {
  CHECK(w.error == "");
  CHECK(w.finite);
  CHECK(w.steps > 0);
  CHECK(w.max_stretch <= 0.05);
  CHECK(w.min_other_after_settle >= 0.5 * cell.W);
}

std::string describe(const Watch& w, const CellParams& cell) {
  std::ostringstream os;
  os << w.steps << " steps, max stretch " << 100 * w.max_stretch << "% (first > 5% at t = " << w.t_first_bad_stretch
     << " s), closest other cell " << w.min_other / cell.W << " W (after settling "
     << w.min_other_after_settle / cell.W << " W, first < W/2 at t = " << w.t_first_deep << " s), shortest spring at the end "
     << w.min_spring_end << " l0" << (w.error.empty() ? "" : "; STOPPED: " + w.error);
  return os.str();
}

// Runs one case with the given integrators and checks the criteria. recover: the case starts
// with coincident particles, and every spring must be back within 5% of l0 at the end.
template <class Params, class Start>
void run_with(const std::vector<std::string>& integrators, const std::string& name, Params&& make_params,
              Start&& make_start, double t_end, double settle = 0, bool recover = false) {
  for (const std::string& integrator : integrators) {
    CAPTURE(name);
    CAPTURE(integrator);
    const ModelParams m = make_params(integrator.c_str());
    const Watch w = run_case(m, make_start(m), t_end, settle);
    MESSAGE(name << " [" << integrator << "]: " << describe(w, m.cell));
    require_stable(w, m.cell);
    if (recover) CHECK(w.min_spring_end >= 0.95);
  }
}

template <class Params, class Start>
void run_both(const std::string& name, Params&& make_params, Start&& make_start, double t_end, double settle = 0,
              bool recover = false) {
  run_with({"dopri5", "rosenbrock"}, name, make_params, make_start, t_end, settle, recover);
}

// Two cells side by side, parallel, 0.3 W apart (depth 0.7 W), shifted by 0.3 l0 along their axis.
Population side_by_side(const ModelParams& m) {
  Population pop = cells(2, m.cell);
  put_cell(pop, 0, m.cell, {0, 0}, 0.0);
  put_cell(pop, 1, m.cell, {0.3 * m.cell.l0(), 0.3 * m.cell.W}, 0.0);
  return pop;
}

// Particles 0..5 along -x; particle 6 back on particle 4 (the angular spring at particle 5 bent
// to pi), then particles 7..9 along +y from there.
Population hairpin(const ModelParams& m) {
  Population pop = cells(1, m.cell);
  const double l0 = m.cell.l0();
  for (int i = 0; i <= 5; ++i) pop.r.row(i) = Eigen::Vector2d(-i * l0, 0);
  pop.r.row(6) = pop.r.row(4);
  for (int i = 7; i < m.cell.N; ++i) pop.r.row(i) = pop.r.row(6) + Eigen::RowVector2d(0, (i - 6) * l0);
  return pop;
}

// Two cells head-on, 1.2 W apart, offset sideways by 0.05 W.
Population head_on(const ModelParams& m) {
  Population pop = cells(2, m.cell);
  put_cell(pop, 0, m.cell, {0, 0}, 0.0);
  put_cell(pop, 1, m.cell, {1.2 * m.cell.W, 0.05 * m.cell.W}, M_PI);
  return pop;
}

Population oblique(const ModelParams& m) { return collision(m.cell, M_PI / 3, 1.2 * m.cell.W); }
Population single(const ModelParams& m) { return init::straight(m.cell, 0.01, 0.3); }

}  // namespace

TEST_CASE("stability: stiff angular springs k^a = 1e-14 and 1e-13 N*m, a 60-degree collision") {
  for (double ka : {1e-14, 1e-13}) {
    auto params = [&](const char* integ) {
      ModelParams m = open_plane(integ);
      m.cell.k_a = ka;
      return m;
    };
    // dopri5 is held at h ~ 1.6e-4 s by k^a = 1e-13 (6000 steps per simulated s): short runs, the
    // cells 1.05 W apart so that they touch after 0.4 s.
    auto start = [](const ModelParams& m) { return collision(m.cell, M_PI / 3, 1.05 * m.cell.W); };
    run_both(ka > 5e-14 ? "k^a 1e-13" : "k^a 1e-14", params, start, ka > 5e-14 ? 2.0 : 4.0);
  }
}

TEST_CASE("stability: stiff contacts k^c = 5e-2 N/m, 60-degree and head-on collisions (also at 1000 pN)") {
  auto params = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.k_c = 5e-2;
    return m;
  };
  run_both("k^c 5e-2, 60 degrees", params, oblique, 5.0);  // touching from ~1.7 s
  run_both("k^c 5e-2, head-on", params, head_on, 5.0);     // touching from ~0.8 s
  auto strong = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.k_c = 5e-2;
    m.cell.F_e = 1000e-12;
    return m;
  };
  run_both("k^c 5e-2, 1000 pN head-on", strong, head_on, 5.0);
}

TEST_CASE("stability: lateral restriction with drag ratio 1e6 (Chapter 3), a 60-degree collision") {
  auto params = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.rules = Rules::Chapter3;
    m.restriction.enabled = true;
    m.restriction.drag_ratio = 1e6;
    return m;
  };
  run_both("restricted 1e6", params, oblique, 8.0);
}

TEST_CASE("stability: engine force 1000 pN (distributed and rear), a free cell and a 60-degree collision") {
  for (EngineKind engine : {EngineKind::Distributed, EngineKind::Rear}) {
    auto params = [&](const char* integ) {
      ModelParams m = open_plane(integ);
      m.cell.F_e = 1000e-12;
      m.cell.engine = engine;
      return m;
    };
    const std::string kind = engine == EngineKind::Rear ? "rear" : "distributed";
    run_both("1000 pN " + kind + ", free", params, single, 8.0);
    run_both("1000 pN " + kind + ", 60 degrees", params, oblique, 8.0);
  }
}

// FINDING (not a numerical failure): at F^e = 1000 pN and the thesis's k^c = 6e-4 N/m a head-on
// collision settles 0.26 W apart (depth 0.74 W) with both integrators: a contact holds at most
// k^c W = 300 pN, a third of the push. With k^c = 5e-2 the same collision keeps 0.97 W (above).
TEST_CASE("stability: 1000 pN head-on with the thesis's k^c (known finding: contact too soft)" *
          doctest::should_fail()) {
  auto params = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.F_e = 1000e-12;
    return m;
  };
  run_both("1000 pN head-on, k^c 6e-4", params, head_on, 8.0);
}

TEST_CASE("stability: N = 2 rods, free and colliding") {
  auto params = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.N = 2;
    return m;
  };
  run_both("N 2, free", params, single, 8.0);
  run_both("N 2, 60 degrees", params, oblique, 8.0);
}

// N = 30: l0 = 0.155 um < W, so segments i and i+2, i+3 of one straight cell are closer than W,
// and so are particles i and i+2. Before docs/MODEL.md D23 the contacts within a cell and the
// bending limiter (reach W) pushed a resting cell apart: 26% stretch after 2-4 ms, both
// integrators. D23 keeps the thesis's meaning for l0 < W: no contact between segments fewer
// than same_cell_gap apart, limiter reach min(W, l0).
TEST_CASE("stability: N = 30, free and colliding") {
  auto params = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.N = 30;
    return m;
  };
  // The stretch appears within 3 ms: 0.5 s runs (dopri5 takes 1200 steps per simulated s here).
  run_both("N 30, free", params, single, 0.5);
  auto touching = [](const ModelParams& m) { return collision(m.cell, M_PI / 3, 1.05 * m.cell.W); };
  run_both("N 30, 60 degrees", params, touching, 0.5);
}

TEST_CASE("stability: cells placed overlapping (side by side 0.3 W apart; crossing at 90 degrees)") {
  // dopri5 with the thesis rule; both integrators with contacts.parallel = "interval".
  run_with({"dopri5"}, "overlap side by side", open_plane, side_by_side, 8.0, 2.0);
  auto interval = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.parallel_contacts = ParallelContacts::Interval;
    return m;
  };
  run_both("overlap side by side, interval", interval, side_by_side, 8.0, 2.0);
  auto cross = [](const ModelParams& m) {
    Population pop = cells(2, m.cell);
    put_cell(pop, 0, m.cell, {0, 0}, 0.0);
    const double mid = -0.5 * (m.cell.N - 1) * m.cell.l0();
    put_cell(pop, 1, m.cell, {mid + 0.1 * m.cell.W, -mid}, -M_PI / 2);
    return pop;
  };
  run_both("overlap crossing", open_plane, cross, 8.0, 8.0);
}

// Rosenbrock with the thesis's contact rule on two exactly parallel overlapping cells: with a
// forward-difference Jacobian, taken across the rule's jump at parallel (D20, entries ~ jump /
// increment), a spring stretched by 43% (dopri5: 0.4%); the minmod Jacobian (docs/NUMERICS.md)
// takes the smooth side's derivative.
TEST_CASE("stability: overlapping parallel cells, rosenbrock, thesis contacts") {
  run_with({"rosenbrock"}, "overlap side by side", open_plane, side_by_side, 8.0, 2.0);
}

TEST_CASE("stability: coincident parallel segments (two cells on top of each other, same and opposite ways)") {
  auto same = [](const ModelParams& m) {
    Population pop = cells(2, m.cell);
    put_cell(pop, 0, m.cell, {0, 0}, 0.0);
    put_cell(pop, 1, m.cell, {0, 0}, 0.0);
    return pop;
  };
  run_both("coincident", open_plane, same, 8.0, 2.0);
  auto opposite = [](const ModelParams& m) {
    Population pop = cells(2, m.cell);
    put_cell(pop, 0, m.cell, {0, 0}, 0.0);
    put_cell(pop, 1, m.cell, {-(m.cell.N - 1) * m.cell.l0(), 0}, M_PI);
    return pop;
  };
  run_both("coincident, opposite", open_plane, opposite, 8.0, 2.0);
}

TEST_CASE("stability: an angular spring bent to pi (a hairpin), dopri5") {
  run_with({"dopri5"}, "hairpin", open_plane, hairpin, 8.0);
}

// Rosenbrock on the hairpin stretched a spring by 27% at atol 2.5e-10 and 2.5e-12 alike (dopri5:
// 4.1%): the angular spring's force flips sign at alpha = +-pi, exactly where the hairpin starts
// (atan2 of a zero cross product), and the stages straddled the flip; a two-sided Jacobian did
// not help (26.6%). Within 0.01 rad of pi the shape is degenerate (Model::degenerate_geometry)
// and rosenbrock steps it explicitly until it has left (docs/NUMERICS.md): 4.1%.
TEST_CASE("stability: an angular spring bent to pi, rosenbrock (explicit steps while degenerate)") {
  run_with({"rosenbrock"}, "hairpin", open_plane, hairpin, 8.0);
}

TEST_CASE("stability: an angular spring bent to 1e-3 rad short of pi, both integrators") {
  auto near_pi = [](const ModelParams& m) {  // the hairpin with particle 6 turned by 1e-3 rad about 5
    Population pop = hairpin(m);
    const double l0 = m.cell.l0(), e = 1e-3;
    pop.r.row(6) = pop.r.row(5) + Eigen::RowVector2d(l0 * std::cos(e), l0 * std::sin(e));
    for (int i = 7; i < m.cell.N; ++i) pop.r.row(i) = pop.r.row(6) + Eigen::RowVector2d(0, (i - 6) * l0);
    return pop;
  };
  run_both("hairpin short of pi", open_plane, near_pi, 8.0);
}

TEST_CASE("stability: coincident particles (zero-length springs) separate to the rest length") {
  auto pair = [](const ModelParams& m) {
    // A straight cell with particle 5 on particle 4: spring 4 has zero length, the others l0.
    Population pop = cells(1, m.cell);
    for (int i = 0; i < m.cell.N; ++i) pop.r.row(i) = Eigen::Vector2d(-(i - (i >= 5)) * m.cell.l0(), 0);
    return pop;
  };
  run_both("particles 4 and 5 coincident", open_plane, pair, 8.0, 0.0, true);
  auto rod = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.N = 2;
    return m;
  };
  auto collapsed = [](const ModelParams& m) { return cells(1, m.cell); };  // both particles at the origin
  run_with({"dopri5"}, "N 2, both particles coincident", rod, collapsed, 8.0, 0.0, true);
}

// An N = 2 rod with both particles at one point, rosenbrock: with a forward-difference Jacobian
// (~ k^l l0 / increment at the zero-length spring) the stage equations suppressed the motion and
// the rod stayed collapsed (spring length 0 after 8 s; dopri5: l0); minmod separates it.
TEST_CASE("stability: N = 2 rod collapsed to a point, rosenbrock") {
  auto rod = [](const char* integ) {
    ModelParams m = open_plane(integ);
    m.cell.N = 2;
    return m;
  };
  auto collapsed = [](const ModelParams& m) { return cells(1, m.cell); };
  run_with({"rosenbrock"}, "N 2, both particles coincident", rod, collapsed, 8.0, 0.0, true);
}

// A cell of N = 10 with all particles at one point. Before docs/MODEL.md D24 it stopped at t = 0
// with both integrators (step collapsed below solver.min_step): the angular spring forces
// k^a alpha / |l| diverged as the springs left zero length. With the lever arm at least l0/10
// dopri5 separates it to the rest length.
TEST_CASE("stability: all ten particles of a cell at one point, dopri5") {
  auto collapsed = [](const ModelParams& m) { return cells(1, m.cell); };
  run_with({"dopri5"}, "all particles coincident", open_plane, collapsed, 8.0, 0.0, true);
}

// Rosenbrock kept that cell collapsed (9 steps over 8 s, shortest spring 2e-8 l0): the
// zero-length springs' pushes cancel on every inner particle, and the stage equations with the
// Jacobian of that state suppressed the motion of the ends. Springs shorter than l0/10 make the
// shape degenerate, and rosenbrock steps it explicitly until they have grown (docs/NUMERICS.md).
TEST_CASE("stability: all ten particles of a cell at one point, rosenbrock (explicit steps while degenerate)") {
  auto collapsed = [](const ModelParams& m) { return cells(1, m.cell); };
  run_with({"rosenbrock"}, "all particles coincident", open_plane, collapsed, 8.0, 0.0, true);
}

// ---- accepted error estimates ----

namespace {

// The model as a bare ODE (no driver: no W/4 check, no events), to read the integrator itself.
struct ModelOde final : OdeSystem {
  Model model;
  Population pop;
  ModelOde(const ModelParams& m, const Population& p) : model(m), pop(p) {}
  void rhs(double, const Positions& y, Positions& f) override { model.velocity(pop, y, f); }
  int block_rows() const override { return pop.N; }
};

template <class Integ>
double largest_accepted_error(Integ& integ, const ModelParams& m, const Population& start, double t_end) {
  ModelOde sys(m, start);
  Positions y = start.r;
  double t = 0;
  try {
    while (t < t_end) integ.step(sys, t, y, t_end - t);
  } catch (const IntegrationError&) {
    // a stop is allowed here (the all-coincident cell); what was accepted before must be finite
  }
  CHECK(y.allFinite());
  return integ.max_accepted_error();
}

}  // namespace

TEST_CASE("stability: no accepted step has a non-finite or too large error estimate (dopri5 and rosenbrock)") {
  struct Named {
    std::string name;
    ModelParams m;
    Population start;
  };
  std::vector<Named> cases;
  ModelParams m = open_plane("dopri5");
  cases.push_back({"overlap side by side", m, side_by_side(m)});
  cases.push_back({"hairpin", m, hairpin(m)});
  cases.push_back({"all coincident", m, cells(1, m.cell)});
  ModelParams stiff = m;
  stiff.cell.k_a = 1e-13;
  cases.push_back({"k^a 1e-13", stiff, oblique(stiff)});
  ModelParams hard = m;
  hard.cell.k_c = 5e-2;
  cases.push_back({"k^c 5e-2 head-on", hard, head_on(hard)});
  for (const Named& c : cases) {
    CAPTURE(c.name);
    Dopri5 dp(c.m.solver.atol, c.m.max_step(), c.m.solver.initial_step, c.m.solver.min_step);
    const double e_dp = largest_accepted_error(dp, c.m, c.start, 0.5);
    Rosenbrock ros(c.m.solver.atol, 0.999 * c.m.max_step(), c.m.solver.initial_step, c.m.solver.min_step);
    const double e_ros = largest_accepted_error(ros, c.m, c.start, 0.5);
    MESSAGE(c.name << ": largest accepted err/atol: dopri5 " << e_dp << " (" << dp.stats().accepted
                   << " steps), rosenbrock " << e_ros << " (" << ros.stats().accepted << " steps)");
    CHECK(std::isfinite(e_dp));
    CHECK(e_dp <= 1.0);
    CHECK(std::isfinite(e_ros));
    CHECK(e_ros <= 1.0);
  }
}

// ---- an unstable run stops with a message naming time, cell and force term ----

namespace {

std::string failure_of(const ModelParams& m, const Population& start, double t_end) {
  Simulation sim(m, start, 1, 1);
  try {
    sim.advance_to(t_end);
  } catch (const IntegrationError& e) {
    return e.what();
  }
  return "";
}

// "unstable at t = <time> s: cell <c> ...; largest force on it: <Term> (<f> pN)".
void check_names_time_cell_term(const std::string& msg) {
  CAPTURE(msg);
  CHECK(msg.find("unstable at t = ") == 0);
  CHECK(msg.find(": cell ") != std::string::npos);
  CHECK(msg.find("largest force on it: ") != std::string::npos);
  CHECK(msg.find(" pN)") != std::string::npos);
}

}  // namespace

TEST_CASE("stability: a step that moves a particle more than W/4 even at solver.min_step stops the run, naming time, "
          "cell and term") {
  for (const char* integ : kIntegrators) {
    CAPTURE(integ);
    ModelParams m = open_plane(integ);
    m.cell.k_c = 5e-2;
    m.solver.atol = 1e-4;  // loose: the steps pass error control, and the driver's bound stops the run
    m.solver.initial_step = m.solver.min_step = 1e-2;  // a 0.7 W overlap moves 0.6 um in 1e-2 s
    const std::string msg = failure_of(m, side_by_side(m), 1.0);
    check_names_time_cell_term(msg);
    CHECK(msg.find("moves more than W/4") != std::string::npos);
    CHECK(msg.find("SegmentContact") != std::string::npos);
  }
}

namespace {

// Cell 0 straight and at rest far away, cell 1 the hairpin: a failure must name cell 1.
Population far_cell_and_hairpin(const ModelParams& m) {
  const Population h = hairpin(m);
  Population pop = cells(2, m.cell);
  put_cell(pop, 0, m.cell, {-40e-6, -40e-6}, 0.0);
  pop.r.bottomRows(m.cell.N) = h.r;
  return pop;
}

// The time in "unstable at t = <time> s: ..." and in the integrator's "... at t = <time> s".
void check_same_time(const std::string& msg) {
  const std::string head = "unstable at t = ";
  const size_t inner = msg.find(" at t = ", head.size());
  REQUIRE(inner != std::string::npos);
  const double outer_t = std::stod(msg.substr(head.size())), inner_t = std::stod(msg.substr(inner + 8));
  CHECK(outer_t == doctest::Approx(inner_t).epsilon(1e-5));
}

// The term named after "largest force on it: " is one of the model's force terms.
std::string named_term(const std::string& msg, const ModelParams& m) {
  const std::string key = "largest force on it: ";
  const size_t at = msg.find(key);
  REQUIRE(at != std::string::npos);
  const std::string term = msg.substr(at + key.size(), msg.find(' ', at + key.size()) - at - key.size());
  const std::vector<std::string> names = Model(m).term_names();
  CHECK(std::find(names.begin(), names.end(), term) != names.end());
  return term;
}

}  // namespace

// The integrators' own stop (step below solver.min_step, which is also how a non-finite state
// shows: a non-finite estimate is never accepted and cuts the step by 10 until it is below the
// floor) goes through Simulation::fail: the cell is the one whose particle had the largest (or a
// non-finite) error estimate in the last rejected attempt, the term its largest force, and the
// integrator's own text ("... step collapsed to ... at t = ... s") is kept.
TEST_CASE("stability: a step collapsing below solver.min_step stops the run, naming time, cell and term") {
  for (const std::string integ : kIntegrators) {
    CAPTURE(integ);
    ModelParams m = open_plane(integ.c_str());
    m.cell.k_a = 1e-13;
    m.solver.atol = 2.5e-14;
    m.solver.initial_step = m.solver.min_step = 1e-3;  // stiff springs need h ~ 1e-4 s
    const std::string msg = failure_of(m, far_cell_and_hairpin(m), 1.0);
    MESSAGE(integ << ": " << msg);
    CHECK(msg.find("step collapsed to") != std::string::npos);
    CHECK(msg.find("(floor 0.001 s)") != std::string::npos);
    if (integ == "rosenbrock")  // the hairpin is degenerate: stepped explicitly, and the text says so
      CHECK(msg.find("Rosenbrock, stepping a degenerate cell shape explicitly: Dormand-Prince step") !=
            std::string::npos);
    check_names_time_cell_term(msg);
    CHECK(msg.find(": cell 1 (its particle ") != std::string::npos);  // the hairpin, not the resting cell
    CHECK(msg.find("has the largest (or a non-finite) error estimate): ") != std::string::npos);
    check_same_time(msg);
    named_term(msg, m);
  }
}

// A last step clipped to the end time may be shorter than solver.min_step: that is no collapse.
TEST_CASE("stability: a final remainder shorter than solver.min_step is taken, not reported as a collapse") {
  for (const std::string integ : kIntegrators) {
    CAPTURE(integ);
    ModelParams m = open_plane(integ.c_str());
    m.solver.min_step = 1e-3;
    Simulation sim(m, single(m), 1, 1);
    sim.advance_to(1.0);
    CHECK_NOTHROW(sim.advance_to(1.0 + 2e-4));  // a 0.2 ms remainder, below the 1 ms floor
    CHECK(sim.time() == doctest::Approx(1.0002).epsilon(1e-12));
    CHECK(sim.population().r.allFinite());
  }
}

// A step already below the floor before any attempt (here: restored with a tiny next step) has no
// error estimate: the cell is then the one with the fastest particle.
TEST_CASE("stability: a step below the floor before any attempt names the cell with the fastest particle") {
  for (const std::string integ : kIntegrators) {
    CAPTURE(integ);
    ModelParams m = open_plane(integ.c_str());
    m.cell.k_a = 1e-13;
    m.solver.initial_step = m.solver.min_step = 1e-3;
    Simulation sim(m, far_cell_and_hairpin(m), 1, 1);
    ResumeState rs = sim.resume_state();
    rs.next_step = 1e-6;
    sim.restore(rs);
    std::string msg;
    try {
      sim.advance_to(1.0);
    } catch (const IntegrationError& e) {
      msg = e.what();
    }
    MESSAGE(integ << ": " << msg);
    check_names_time_cell_term(msg);
    CHECK(msg.find("unstable at t = 0 s: cell 1 (its particle ") == 0);
    CHECK(msg.find("has the largest (or a non-finite) velocity): ") != std::string::npos);
    CHECK(msg.find("step collapsed to 1e-06 s (floor 0.001 s) at t = 0 s") != std::string::npos);
    CHECK(named_term(msg, m) == "AngularSpring");
  }
}

TEST_CASE("stability: a non-finite state stops the run, naming time, cell and term") {
  for (const std::string integ : kIntegrators) {
    CAPTURE(integ);
    const ModelParams m = open_plane(integ.c_str());
    Population pop = cells(2, m.cell);
    put_cell(pop, 0, m.cell, {-40e-6, -40e-6}, 0.0);
    put_cell(pop, 1, m.cell, {0, 0}, 0.3);
    pop.r(m.cell.N + 3, 0) = std::numeric_limits<double>::quiet_NaN();
    const std::string msg = failure_of(m, pop, 1.0);
    MESSAGE(integ << ": " << msg);
    CAPTURE(msg);
    CHECK(msg.find("unstable at t = 0 s: cell 1 (its particle ") == 0);
    CHECK(msg.find("step collapsed to") != std::string::npos);
    CHECK(msg.find("largest force on it: ") != std::string::npos);
    CHECK(msg.find("(non-finite pN)") != std::string::npos);
    if (integ == "rosenbrock")  // a non-finite state is not a degenerate shape: rosenbrock's own stop
      CHECK(msg.find("): Rosenbrock step collapsed to") != std::string::npos);
    named_term(msg, m);
  }
}

TEST_CASE("stability: a run that becomes unstable keeps the frames it wrote") {
  const test::Scratch dir("myxo_stability_");
  // Two rods (N = 2, soft k^l so that dopri5 may take the maximum step): rod 1 glides at 60 degrees
  // towards rod 0 and touches it after ~9 s; with k^c = 10 N/m and loose error control (atol 1 m)
  // the first contact step moves it by more than W/4 even at the 0.05 s floor: the W/4 stop, after
  // the frames at 0, 3 and 6 s.
  ModelParams m0 = open_plane("dopri5");
  m0.cell.N = 2;
  const Population start = collision(m0.cell, M_PI / 3, 2.0 * m0.cell.W);
  {
    std::ofstream csv(dir("cells.csv"));
    csv << "cell,particle,x_um,y_um,direction\n";
    for (int c = 0; c < 2; ++c)
      for (int i = 0; i < m0.cell.N; ++i)
        csv << c << "," << i << "," << std::setprecision(17) << start.r(c * m0.cell.N + i, 0) * 1e6 << ","
            << start.r(c * m0.cell.N + i, 1) * 1e6 << ",1\n";
  }
  Scenario s = parse_scenario(R"(
threads = 1
[cell]
particles = 2
k_linear = 1e-5
k_contact = 10
[reversal]
enabled = false
[domain]
kind = "open"
[init]
kind = "csv"
file = "cells.csv"
[solver]
integrator = "dopri5"
atol = 1.0
initial_step = 0.05
min_step = 0.05
[output]
duration = 1
frame_interval = 0.05
)",
                              dir("unstable.toml"));
  RunOptions opt;
  opt.trajectory = dir("trajectory.h5");
  opt.summary = dir("summary.json");
  std::string msg;
  try {
    run_scenario(s, opt);
  } catch (const IntegrationError& e) {
    msg = e.what();
  }
  MESSAGE(msg);
  check_names_time_cell_term(msg);
  CHECK(msg.find("moves more than W/4") != std::string::npos);
  const TrajectoryReader reader(opt.trajectory);
  CHECK(reader.frames() >= 3);
  for (int i = 0; i < reader.frames(); ++i) {
    const Frame f = reader.read(i);
    CHECK(f.time == doctest::Approx(3.0 * i));
    for (double x : f.position) CHECK(std::isfinite(x));
  }
  // The summary says the run failed, and why (the same message).
  std::ifstream js(opt.summary);
  const std::string summary((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  CHECK(summary.find("\"status\": \"failed\"") != std::string::npos);
  CHECK(summary.find("\"error\": \"" + msg + "\"") != std::string::npos);
}
