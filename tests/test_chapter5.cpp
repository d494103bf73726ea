// Chapter 5 beyond the guiding forces (test_guiding.cpp): reversal suppression during a head-to-tail
// interaction (thesis 5.3, docs/MODEL.md D30) and the shipped Movie 5.x scenarios.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "myxo/analysis.hpp"
#include "myxo/init.hpp"
#include "myxo/laws/guiding.hpp"
#include "myxo/segment.hpp"
#include "myxo/reversals.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/scenario.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::follower_and_leader;

namespace {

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

namespace {
struct MovieRow {
  const char* name;
  double k_a;       // N*m: very flexible 1e-18 ... very rigid 1e-15 (B = 7e-25 ... 6e-22 J*m, D10)
  const char* guiding;  // the one guiding case switched on, or nullptr
  double F_max_pN;
  bool high, reversing, suppression;
  bool spiral = false;  // starts as one spiral aggregate (5.16-5.19)
};
constexpr double VF = 1e-18, FL = 1e-17, RI = 1e-16, VR = 1e-15;
constexpr const char* A = "guiding.head_tail_adhesion";
constexpr const char* B = "guiding.active_following";
constexpr const char* C = "guiding.passive_following";
// MOVIES.md, Chapter 5.
const MovieRow kMovies[] = {
    {"5.1", FL, nullptr, 200, false, false, false}, {"5.2", FL, C, 200, false, false, false},
    {"5.3", FL, B, 200, false, false, false},       {"5.4", FL, A, 200, false, false, false},
    {"5.5", FL, B, 100, false, false, false},       {"5.6", VF, nullptr, 200, false, false, false},
    {"5.7", RI, nullptr, 200, false, false, false}, {"5.8", VR, nullptr, 200, false, false, false},
    {"5.9", VF, B, 200, false, false, false},       {"5.10", RI, B, 200, false, false, false},
    {"5.11", VR, B, 200, false, false, false},      {"5.12", VF, B, 200, false, false, false},
    {"5.13", FL, B, 200, false, false, false},      {"5.14", RI, B, 200, false, false, false},
    {"5.15", VR, B, 200, false, false, false},      {"5.16", VR, B, 200, false, false, false, true},
    {"5.17", RI, B, 200, false, false, false, true}, {"5.18", FL, B, 200, false, false, false, true},
    {"5.19", VF, B, 200, false, false, false, true}, {"5.20", VF, nullptr, 200, true, false, false},
    {"5.21", FL, nullptr, 200, true, false, false}, {"5.22", RI, nullptr, 200, true, false, false},
    {"5.23", VR, nullptr, 200, true, false, false}, {"5.24", VF, B, 200, true, false, false},
    {"5.25", FL, B, 200, true, false, false},       {"5.26", RI, B, 200, true, false, false},
    {"5.27", VR, B, 200, true, false, false},       {"5.28", VF, B, 200, false, true, false},
    {"5.29", FL, B, 200, false, true, false},       {"5.30", RI, B, 200, false, true, false},
    {"5.31", VR, B, 200, false, true, false},       {"5.32", VF, B, 200, false, true, true},
    {"5.33", FL, B, 200, false, true, true},        {"5.34", RI, B, 200, false, true, true},
    {"5.35", VR, B, 200, false, true, true},        {"5.36", VF, nullptr, 200, false, true, true},
    {"5.37", FL, nullptr, 200, false, true, true},  {"5.38", RI, nullptr, 200, false, true, true},
    {"5.39", VR, nullptr, 200, false, true, true},
};
std::string movie_path(const char* name) { return std::string(MYXO_SOURCE_DIR) + "/scenarios/movie-" + name + ".toml"; }
}  // namespace

TEST_CASE("Movie 5.x scenarios carry the thesis's Chapter 5 parameters (MOVIES.md, 5.2)") {
  for (const MovieRow& row : kMovies) {
    CAPTURE(row.name);
    const Scenario s = load_scenario(movie_path(row.name));
    const ModelParams& m = s.model;
    CHECK(m.cell.k_a == doctest::Approx(row.k_a).epsilon(0.01));
    for (const char* key : {A, B, C}) CHECK((law_value(m, key, 0) != 0) == (row.guiding == key));
    CHECK(law_value(m, guiding_key::max_force, 0) == doctest::Approx(row.F_max_pN * 1e-12));
    CHECK(law_value(m, guiding_key::distance, 0) == doctest::Approx(0.25e-6));
    CHECK(m.cell.k_c == doctest::Approx(row.high ? 2e-3 : 1e-2));  // 5.2
    CHECK(m.domain.periodic);
    const double density = s.init.cells / (m.domain.side * m.domain.side) * 1e-4;  // cm^-2
    CHECK(density == doctest::Approx(row.high ? 4e7 : 5e6).epsilon(1e-9));
    CHECK(s.init.kind == (row.spiral ? InitKind::Spiral : row.high ? InitKind::AlignedPacked : InitKind::Random));
    CHECK(m.reversal.enabled == row.reversing);
    CHECK((law_value(m, reversal_suppression_key, 0) != 0) == row.suppression);
    CHECK(m.rules == Rules::Chapter3);
    CHECK(m.cell.engine == EngineKind::Distributed);
    CHECK_FALSE(m.restriction.enabled);
    CHECK(s.output.duration == doctest::Approx(360 * 60.0));  // 6 h
    const std::string n = row.name;
    const bool strain = n == "5.12" || n == "5.13" || n == "5.14" || n == "5.15";  // strain-energy colouring
    CHECK(s.output.colouring == (strain ? "strain" : "speed"));
  }
}

TEST_CASE("Movie 5.x scenarios run: 40 cells for 1 s each, every guiding and suppression term constructed") {
  for (const MovieRow& row : kMovies) {
    CAPTURE(row.name);
    Scenario s = load_scenario(movie_path(row.name));
    apply_overrides(s, {"init.cells=40", "output.duration=0.2", "output.frame_interval=0.1"});
    Simulation sim(s.model, initial_population(s, s.model), s.seed, 1);
    const auto terms = sim.force_terms();
    const std::string want = row.guiding == A ? "HeadTailAdhesion" : row.guiding == B ? "ActiveFollowing"
                             : row.guiding == C ? "PassiveFollowing" : "";
    for (const char* name : {"HeadTailAdhesion", "ActiveFollowing", "PassiveFollowing"})
      CHECK((std::find(terms.begin(), terms.end(), name) != terms.end()) == (want == name));
    REQUIRE_NOTHROW(sim.advance_to(1.0));
    CHECK(sim.time() == 1.0);
  }
}

TEST_CASE("init.kind = spiral: one aggregate, no two cells closer than W, every head but the innermost engaged (D32)") {
  const Scenario s = load_scenario(movie_path("5.17"));
  const Population p = initial_population(s, s.model);
  REQUIRE(p.cells() == 500);
  const double box = s.model.domain.side, W = s.model.cell.W;
  // Every cell's segments stay W apart from every other cell's (brute force over pairs of cells).
  double closest = 1e9, R = 0;
  const int N = p.N;
  const Eigen::RowVector2d centre(box / 2, box / 2);
  for (int a = 0; a < p.cells(); ++a) {
    for (int i = 0; i < N; ++i) R = std::max(R, (p.r.row(a * N + i) - centre).norm());
    for (int b = a + 1; b < p.cells(); ++b) {
      if ((p.r.row(a * N) - p.r.row(b * N)).norm() > 2 * s.model.cell.L) continue;  // too far to touch
      for (int i = 0; i + 1 < N; ++i)
        for (int j = 0; j + 1 < N; ++j) {
          const ClosestPoints cp = closest_points(p.r.row(a * N + i).transpose(), p.r.row(a * N + i + 1).transpose(),
                                                  p.r.row(b * N + j).transpose(), p.r.row(b * N + j + 1).transpose());
          closest = std::min(closest, std::sqrt(cp.dist2));
        }
    }
  }
  MESSAGE("spiral of 500 cells: radius " << R * 1e6 << " um, closest cells " << closest * 1e6 << " um");
  CHECK(closest >= W * (1 - 1e-9));
  CHECK(closest < 1.2 * W);  // packed: neighbouring turns almost touch
  CHECK(R < box / 2);
  // Chained head to tail along the arm: every head but the innermost cell's is within the guiding range.
  HeadEngagement eng(GuidingGeometry::from(s.model));
  std::vector<char> held;
  eng.engaged(p, held);
  CHECK(std::count(held.begin(), held.end(), 1) == p.cells() - 1);
  CHECK(held[0] == 0);
  // Springs at rest length along the arm (the cells are bent to it, not stretched).
  for (int c = 0; c < p.cells(); c += 50)
    for (int i = 0; i + 1 < N; ++i)
      CHECK((p.r.row(c * N + i + 1) - p.r.row(c * N + i)).norm() == doctest::Approx(s.model.cell.l0()).epsilon(1e-3));
  // A spiral that does not fit its box is refused.
  CHECK_THROWS_AS(init::spiral(s.model.cell, 500, 30e-6), std::runtime_error);
}

TEST_CASE("rotating aggregates (D77): the 500-cell spiral turning rigidly is one aggregate; gliding straight it is none") {
  const Scenario s = load_scenario(movie_path("5.17"));
  const Population p = initial_population(s, s.model);
  const double box = s.model.domain.side, omega = 1e-3;  // 1/s
  Frame f;
  f.N = p.N;
  f.width = s.model.cell.W;
  f.periodic = true;
  f.box[0] = f.box[1] = box;
  for (Eigen::Index i = 0; i < p.r.rows(); ++i) {
    const double x = p.r(i, 0), y = p.r(i, 1);
    f.position.insert(f.position.end(), {x, y});
    f.velocity.insert(f.velocity.end(), {-omega * (y - box / 2), omega * (x - box / 2)});
  }
  for (int c = 0; c < p.cells(); ++c) f.direction.push_back(p.ke[c]);
  const analysis::Rotation rot = analysis::find_rotating(f);
  CHECK(rot.aggregates == 1);
  CHECK(rot.rotating_fraction == 1.0);
  for (size_t k = 0; k < f.velocity.size(); k += 2) {  // the same cells all gliding +x
    f.velocity[k] = s.model.cell.v_b;
    f.velocity[k + 1] = 0;
  }
  CHECK(analysis::find_rotating(f).aggregates == 0);
  CHECK(analysis::milling_order(f, analysis::find_clusters(f, analysis::RotationOptions{}.contact)).at(0) < 1e-9);
}
