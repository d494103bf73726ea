// Short-range guiding (thesis 5.2): head-to-tail adhesion, the first Chapter 5 force law.
#include <doctest/doctest.h>

#include <algorithm>

#include "myxo/laws/head_tail_adhesion.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/scenario.hpp"

using namespace myxo;

namespace {

// Two straight cells on the x axis heading +x (k^e = +1: particle 0 leads): the leader's tail
// (its particle N-1) lies `gap` beyond W ahead of the follower's head (particle 0).
Population follower_and_leader(const CellParams& c, double gap) {
  Population p;
  p.resize(2, c.N);
  const double l0 = c.l0();
  for (int i = 0; i < c.N; ++i) {
    p.r.row(i) = Eigen::RowVector2d(-i * l0, 0);                                      // follower
    p.r.row(c.N + i) = Eigen::RowVector2d(c.W + gap + (c.N - 1 - i) * l0, 0);          // leader
  }
  return p;
}

ModelParams guided(double F_max_pN = 200, double d_g_um = 0.25) {
  ModelParams m;
  m.domain.periodic = false;
  m.contacts = m.bending_limiter = false;  // the adhesion alone
  m.reversal.enabled = false;
  m.law_values["guiding.head_tail_adhesion"] = 1;
  m.law_values["guiding.max_force"] = F_max_pN * 1e-12;
  m.law_values["guiding.distance"] = d_g_um * 1e-6;
  return m;
}

Positions forces(const ModelParams& m, const Population& p) {
  Model model(m);
  Positions F;
  model.forces(p, p.r, F);
  return F;
}

}  // namespace

TEST_CASE("HeadTailAdhesion: k^g (d - W) between head and tail for W < d < W + d_g, F^g_max at the edge (D28)") {
  const ModelParams m = guided();
  const CellParams& c = m.cell;
  const int N = c.N;
  const double d_g = 0.25e-6, F_max = 200e-12;
  CHECK(Model(m).term_names() == std::vector<std::string>{"LinearSpring", "AngularSpring", "DistributedEngine",
                                                          "HeadTailAdhesion"});
  for (double frac : {0.2, 0.5, 1 - 1e-9}) {
    CAPTURE(frac);
    const Population p = follower_and_leader(c, frac * d_g);
    // The engines alone (no adhesion) for comparison.
    ModelParams off = m;
    off.law_values["guiding.head_tail_adhesion"] = 0;
    const Positions F = forces(m, p) - forces(off, p);
    // Follower's head (row 0) pulled forward (+x), leader's tail (row 2N-1) back, equal and opposite.
    CHECK(F(0, 0) == doctest::Approx(F_max * frac).epsilon(1e-9));
    CHECK(F(2 * N - 1, 0) == doctest::Approx(-F_max * frac).epsilon(1e-9));
    CHECK(F.col(0).sum() == doctest::Approx(0).scale(1e-12 * F_max));
    CHECK(F.col(1).cwiseAbs().maxCoeff() == 0);
    CHECK(F.rowwise().norm().maxCoeff() == doctest::Approx(F_max * frac).epsilon(1e-9));  // only the poles
  }
  // Beyond the edge, and in contact (d <= W): nothing.
  ModelParams off = m;
  off.law_values["guiding.head_tail_adhesion"] = 0;
  for (double gap : {d_g * (1 + 1e-6), 2 * d_g, -0.1e-6}) {
    CAPTURE(gap);
    const Population p = follower_and_leader(c, gap);
    CHECK((forces(m, p) - forces(off, p)).cwiseAbs().maxCoeff() == 0);
  }
  // A head facing a head is not a head-to-tail pair.
  Population p = follower_and_leader(c, 0.5 * d_g);
  p.ke[1] = -1;  // the leader now heads -x: its particle N-1 is its head
  CHECK((forces(m, p) - forces(off, p)).cwiseAbs().maxCoeff() == 0);
}

TEST_CASE("HeadTailAdhesion: 100 pN engine plus 200 pN guiding moves the follower at 3 v_b (thesis 5.2)") {
  const ModelParams m = guided();
  const Population p = follower_and_leader(m.cell, 0.25e-6 * (1 - 1e-12));
  Model model(m);
  Positions v;
  model.velocity(p, p.r, v);
  const int N = m.cell.N;
  const double vb = m.cell.v_b;
  // A straight cell along x: mean v_x = sum F_x / (N zeta^t); springs sum to zero.
  CHECK(v.topRows(N).col(0).mean() == doctest::Approx(3 * vb).epsilon(1e-6));     // follower: (100 + 200) / 100
  CHECK(v.bottomRows(N).col(0).mean() == doctest::Approx(-vb).epsilon(1e-6));     // leader: (100 - 200) / 100
}

TEST_CASE("HeadTailAdhesion: scenario keys, units and the leave-out rule") {
  const Scenario none = parse_scenario("", "x.toml");
  const auto names = Model(none.model).term_names();
  CHECK(std::find(names.begin(), names.end(), "HeadTailAdhesion") == names.end());  // off by default
  const Scenario s = parse_scenario("[guiding]\nhead_tail_adhesion = true\nmax_force = 100\ndistance = 0.3\n", "x.toml");
  CHECK(s.model.law_values.at("guiding.max_force") == 100 * 1e-12);
  CHECK(s.model.law_values.at("guiding.distance") == 0.3 * 1e-6);
  const auto on = Model(s.model).term_names();
  CHECK(std::find(on.begin(), on.end(), "HeadTailAdhesion") != on.end());
  CHECK_THROWS_WITH_AS(parse_scenario("[guiding]\nmax_force = -1\n", "x.toml"),
                       "x.toml: guiding.max_force: -1 is out of range; allowed: > 0 pN", ScenarioError);
}

TEST_CASE("HeadTailAdhesion in 3D: the same pair lifted to z = W/2 gives the same forces, none along z") {
  const ModelParams m = guided();
  const Population p2 = follower_and_leader(m.cell, 0.1e-6);
  Population p3;
  p3.resize(2, m.cell.N, 3);
  p3.r.leftCols(2) = p2.r;
  p3.r.col(2).setConstant(0.25e-6);
  const Positions F2 = forces(m, p2), F3 = forces(m, p3);
  CHECK((F3.leftCols(2) - F2).cwiseAbs().maxCoeff() <= 1e-9 * F2.cwiseAbs().maxCoeff());
  CHECK(F3.col(2).cwiseAbs().maxCoeff() == 0);
  CHECK(F3(0, 0) > 0);  // the follower's head pulled forward in 3D too
}
