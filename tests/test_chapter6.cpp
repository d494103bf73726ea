// Chapter 6, the 3D model's additions (thesis 6.2; docs/MODEL.md D65-D69): the substratum
// reaction, the biofilm membership and the pseudo surface tension, the 3D starts, and the shipped
// Movie 6.x scenarios.
#include <doctest/doctest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "myxo/biofilm.hpp"
#include "myxo/h5md.hpp"
#include "myxo/init.hpp"
#include "myxo/laws/substratum.hpp"
#include "myxo/laws/surface_tension.hpp"
#include "myxo/model.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/rng.hpp"
#include "myxo/scenario.hpp"
#include "myxo/simulation.hpp"
#include "support/test_support.hpp"

using namespace myxo;

namespace {
constexpr double um = 1e-6;

// Table 2.1 cells on the open plane, no reversals, the 3D model (model.dim = 3).
ModelParams open_3d() {
  ModelParams m = test::open_plane("dopri5");
  m.law_values[dim_key::dim] = 3;
  return m;
}

// Particle p's biofilm membership at pop.r, through the Model's own evaluation.
std::vector<uint8_t> membership(const ModelParams& m, const Population& pop) {
  NeighbourGrid grid;
  const BiofilmRule rule = biofilm_rule(m);
  grid.build(pop, pop.r, rule.W + rule.d_e, rule.box);
  Biofilm film(rule);
  std::vector<uint8_t> in;
  film.compute(pop, pop.r, grid, in);
  return in;
}

// A straight cell along x with its axis at height z: particle 0 at (x0, y0), the rest along -x.
void place(Population& p, int c, double x0, double y0, double z, double slope = 0) {
  const double l0 = CellParams().l0();
  for (int i = 0; i < p.N; ++i) p.r.row(c * p.N + i) << x0 - i * l0 * std::cos(slope), y0, z + i * l0 * std::sin(slope);
}
}  // namespace

TEST_CASE("model.dim = 3 builds Substratum and SurfaceTension; a 2D scene builds neither") {
  const ModelParams m2 = test::open_plane("dopri5"), m3 = open_3d();
  const auto t2 = Model(m2).term_names(), t3 = Model(m3).term_names();
  for (const char* law : {"Substratum", "SurfaceTension"}) {
    CHECK(std::find(t2.begin(), t2.end(), law) == t2.end());
    CHECK(std::find(t3.begin(), t3.end(), law) != t3.end());
  }
  ModelParams off = m3;
  off.law_values[surface_key::enabled] = 0;
  const auto t = Model(off).term_names();
  CHECK(std::find(t.begin(), t.end(), "SurfaceTension") == t.end());
  CHECK(substratum_stiffness(m3) == m3.cell.k_c);  // k^r = k^c (6.2)
}

TEST_CASE("the substratum reaction: k^r (W/2 - r_z) upwards below W/2, nothing above; its energy's gradient") {
  ModelParams m = open_3d();
  m.law_values[surface_key::enabled] = 0;
  Population p;
  p.resize(1, m.cell.N, 3);
  place(p, 0, 0, 0, 0.2 * um);  // 0.05 um into the plane
  p.r(3, 2) = 0.3 * um;         // one particle above W/2: no reaction
  const Substratum sub(substratum_stiffness(m), m.cell.W);
  BodyAxes ax;
  Positions F = Positions::Zero(p.r.rows(), 3);
  sub.add(ForceContext{p, p.r, ax, nullptr}, 0, 1, F);
  CHECK(F(0, 2) == doctest::Approx(m.cell.k_c * 0.05 * um));
  CHECK(F(0, 0) == 0);
  CHECK(F(3, 2) == 0);
  const double h = 1e-12;
  Positions r1 = p.r, r2 = p.r;
  r1(0, 2) += h;
  r2(0, 2) -= h;
  const double dE = (*sub.energy(ForceContext{p, r1, ax, nullptr}, 0, 1) - *sub.energy(ForceContext{p, r2, ax, nullptr}, 0, 1)) / (2 * h);
  CHECK(-dE == doctest::Approx(F(0, 2)).epsilon(1e-6));
}

TEST_CASE("a free cell on the substratum glides at v_b and stays at z = W/2 (1%)") {
  const ModelParams m = open_3d();
  const Population p = init::on_substratum(init::straight(m.cell, 0.0, 0.0), m.cell.W);
  Simulation sim(m, p, 1, 1);
  const double T = 60;
  sim.advance_to(T);
  const Positions& r = sim.population().r;
  const double dx = r(0, 0) - p.r(0, 0);
  MESSAGE("free cell: " << dx / T / m.cell.v_b << " v_b, z in [" << r.col(2).minCoeff() / um << ", "
                        << r.col(2).maxCoeff() / um << "] um");
  CHECK(dx / T == doctest::Approx(m.cell.v_b).epsilon(0.01));
  for (Eigen::Index i = 0; i < r.rows(); ++i) CHECK(std::abs(r(i, 2) - 0.5 * m.cell.W) <= 0.01 * 0.5 * m.cell.W);
  CHECK(std::abs(r(0, 1)) < 1e-3 * um);
}

TEST_CASE("a lifted cell has no engine, falls under -k^s F^e/N z-hat, lands within d_e of the substratum and glides on") {
  const ModelParams m = open_3d();
  Population p = init::on_substratum(init::straight(m.cell, 0.0, 0.0), m.cell.W);
  p.r.col(2).setConstant(2 * um);
  for (uint8_t in : membership(m, p)) CHECK(in == 0);  // floating alone: out of the biofilm
  Model model(m);
  Positions v;
  model.velocity(p, p.r, v);
  const double fall = 20 * (m.cell.F_e / m.cell.N) / m.cell.zeta_n();  // k^s F^e/N over the normal drag: 10 v_b
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    CHECK(std::abs(v(i, 0)) < 1e-9 * m.cell.v_b);  // no engine
    CHECK(v(i, 2) == doctest::Approx(-fall).epsilon(1e-9));
  }
  Simulation sim(m, p, 1, 1);
  sim.advance_to(10);  // 1.75 um at 10 v_b = 2.6 s
  const Positions& r = sim.population().r;
  const double top = 0.5 * m.cell.W + 0.05 * um;
  CHECK(r.col(2).maxCoeff() < top);
  CHECK(r.col(2).minCoeff() >= 0.5 * m.cell.W - 1e-3 * um);
  const double x10 = r(0, 0);
  sim.advance_to(40);
  const double speed = (sim.population().r(0, 0) - x10) / 30;
  MESSAGE("landed: z in [" << r.col(2).minCoeff() / um << ", " << r.col(2).maxCoeff() / um << "] um, then " << speed / m.cell.v_b << " v_b");
  CHECK(speed == doctest::Approx(m.cell.v_b).epsilon(0.01));
}

TEST_CASE("biofilm: a cell resting on another is in it, a cell floating alone is not, nor one 0.1 um above") {
  const ModelParams m = open_3d();
  const double W = m.cell.W;
  Population p;
  p.resize(2, m.cell.N, 3);
  place(p, 0, 0, 0, 0.5 * W);      // on the substratum
  place(p, 1, 0, 0, 0.5 * W + W);  // resting on it (d = W)
  auto in = membership(m, p);
  // Parallel segments meet at the closest points' P = 0 end: particles 0..8 of the upper cell touch
  // the lower cell; particle 9 (only in segment 8, whose contacts are all at its P = 0 end) touches
  // nothing and is outside: the thesis's segment-wise rule, kept as it is (docs/MODEL.md D66).
  for (int i = 0; i < m.cell.N; ++i) CHECK(in[static_cast<size_t>(i)] == 1);
  for (int i = 0; i + 1 < m.cell.N; ++i) CHECK(in[static_cast<size_t>(m.cell.N + i)] == 1);
  CHECK(in[static_cast<size_t>(2 * m.cell.N - 1)] == 0);
  place(p, 1, 0, 0, 0.5 * W + W + 0.04 * um);  // a gap of 0.04 um < d_e: still in
  in = membership(m, p);
  CHECK(in[static_cast<size_t>(m.cell.N)] == 1);
  place(p, 1, 0, 0, 0.5 * W + W + 0.1 * um);  // 0.1 um > d_e: floating
  in = membership(m, p);
  for (int i = 0; i < m.cell.N; ++i) CHECK(in[static_cast<size_t>(m.cell.N + i)] == 0);
  // A cell on the cell on the substratum, beside the upper one (d = W from it, 0.71 W from the
  // lowest): a chain through two other cells.
  Population q;
  q.resize(3, m.cell.N, 3);
  place(q, 0, 0, 0, 0.5 * W);
  place(q, 1, 0, 0, 1.5 * W);
  place(q, 2, 0, W, 1.5 * W);
  in = membership(m, q);
  CHECK(in[static_cast<size_t>(2 * m.cell.N)] == 1);
}

TEST_CASE("biofilm: searched by 2 threads, the same members and contacts as by 1 (300 cells in three layers)") {
  const ModelParams m = open_3d();
  const double W = m.cell.W;
  Population p;
  p.resize(300, m.cell.N, 3);  // 10 blocks of 32 cells: the search runs in parallel
  Rng rng(6);
  for (int c = 0; c < 300; ++c)  // a 20 um square, three layers W apart: many chains of contacts
    place(p, c, rng.uniform(0, 20 * um), rng.uniform(0, 20 * um), (0.5 + (c % 3)) * W + rng.uniform(0, 0.03 * um),
          rng.uniform(-0.02, 0.02));
  std::vector<uint8_t> in[2];
  std::vector<std::pair<int, int>> contacts[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    NeighbourGrid grid;
    const BiofilmRule rule = biofilm_rule(m);
    grid.build(p, p.r, rule.W + rule.d_e, rule.box);
    Biofilm film(rule);
    film.compute(p, p.r, grid, in[t]);
    contacts[t] = film.contacts();
  }
  const long members = std::count(in[0].begin(), in[0].end(), 1);
  MESSAGE(members << " of " << p.particles() << " particles in, " << contacts[0].size() << " contacts");
  CHECK(contacts[0].size() > 500);
  CHECK(members > p.particles() / 3 + 100);  // more than the roots: chains through upper layers
  CHECK(members < p.particles());           // and not everything
  CHECK(in[0] == in[1]);
  CHECK(contacts[0] == contacts[1]);
}

TEST_CASE("biofilm: the same-cell rule stops a zigzag chain up two cells side by side (6.2)") {
  // Two parallel cells side by side (W apart in y), the second shifted half a segment along the
  // axis, tilted 20 degrees up from particle 0 of the first, which alone touches the substratum.
  // Every particle of one cell touches two of the other (a ladder): without the rule the chain
  // X0 -> Y0 -> X1 -> Y1 -> ... would hold both cells in the biofilm by one end (the thesis's case).
  const ModelParams m = open_3d();
  const double W = m.cell.W, l0 = m.cell.l0(), th = 20 * M_PI / 180;
  Population p;
  p.resize(2, m.cell.N, 3);
  for (int i = 0; i < m.cell.N; ++i) {
    p.r.row(i) << i * l0 * std::cos(th), 0, 0.5 * W + i * l0 * std::sin(th);
    const double a = (i + 0.5) * l0;
    p.r.row(m.cell.N + i) << a * std::cos(th), W, 0.5 * W + a * std::sin(th);
  }
  const auto in = membership(m, p);
  CHECK(in[0] == 1);                                  // the root
  CHECK(in[static_cast<size_t>(m.cell.N)] == 1);      // Y0: one contact from the root
  int others = 0;
  for (int k = 0; k < 2 * m.cell.N; ++k) others += k != 0 && k != m.cell.N && in[static_cast<size_t>(k)];
  CHECK(others == 0);                                 // X1 would need the chain X0 -> Y0 -> X1
}

namespace {
struct MovieRow {
  const char* name;
  double k_a;        // N*m: very flexible 1e-18 ... very rigid 1e-15 (B = 7e-25 ... 6e-22 J*m, D10)
  double F_max_pN;   // active following's F^g_max, 0: no guiding
  InitKind start;
};
constexpr double VF = 1e-18, FL = 1e-17, RI = 1e-16, VR = 1e-15;
// MOVIES.md, Chapter 6.
const MovieRow kMovies[] = {
    {"6.1", VR, 0, InitKind::Random},        {"6.2", VF, 200, InitKind::Random},
    {"6.3", FL, 200, InitKind::Random},      {"6.4", VR, 200, InitKind::Spiral},
    {"6.5", RI, 200, InitKind::Spiral},      {"6.6", FL, 200, InitKind::Spiral},
    {"6.7", VF, 200, InitKind::Spiral},      {"6.8", VR, 1000, InitKind::Spiral},
    {"6.9", RI, 1000, InitKind::Spiral},     {"6.10", FL, 1000, InitKind::Spiral},
    {"6.11", VF, 1000, InitKind::Spiral},    {"6.12", VF, 200, InitKind::Dropped},
    {"6.13", FL, 200, InitKind::Dropped},
};
std::string movie_path(const char* name) { return std::string(MYXO_SOURCE_DIR) + "/scenarios/movie-" + name + ".toml"; }
}  // namespace

TEST_CASE("Movie 6.x scenarios carry the thesis's Chapter 6 parameters (MOVIES.md, 6.2, 6.A)") {
  for (const MovieRow& row : kMovies) {
    const std::string movie = row.name;
    CAPTURE(movie);
    const Scenario s = load_scenario(movie_path(row.name));
    const ModelParams& m = s.model;
    const bool high = row.start == InitKind::Dropped;
    CHECK(scene_dim(m) == 3);
    CHECK(m.cell.k_a == doctest::Approx(row.k_a).epsilon(0.01));
    CHECK(m.cell.k_c == doctest::Approx(high ? 2e-3 : 1e-2));
    CHECK(substratum_stiffness(m) == m.cell.k_c);  // k^r = k^c
    CHECK(law_value(m, surface_key::enabled, 0) == 1);
    CHECK(law_value(m, surface_key::scale, 0) == 20);
    CHECK(law_value(m, surface_key::separation, 0) == doctest::Approx(0.05e-6));
    CHECK((law_value(m, "guiding.active_following", 0) != 0) == (row.F_max_pN > 0));
    CHECK(law_value(m, "guiding.head_tail_adhesion", 0) == 0);
    CHECK(law_value(m, "guiding.passive_following", 0) == 0);
    if (row.F_max_pN > 0) CHECK(law_value(m, "guiding.max_force", 0) == doctest::Approx(row.F_max_pN * 1e-12));
    CHECK(s.init.kind == row.start);
    const double density = s.init.cells / (m.domain.side * m.domain.side) * 1e-4;  // cm^-2
    CHECK(density == doctest::Approx(high ? 4e7 : 5e6).epsilon(1e-9));
    CHECK_FALSE(m.reversal.enabled);
    CHECK_FALSE(m.restriction.enabled);
    CHECK(m.cell.engine == EngineKind::Distributed);
    CHECK(m.cell.F_e == doctest::Approx(100e-12));
    CHECK(s.output.view == "perspective");
  }
}

TEST_CASE("Movie 6.x scenarios run: 40 cells for 1 s each, in 3D, with every Chapter 6 term") {
  for (const MovieRow& row : kMovies) {
    const std::string movie = row.name;
    CAPTURE(movie);
    Scenario s = load_scenario(movie_path(row.name));
    apply_overrides(s, {"init.cells=40", "output.duration=0.2", "output.frame_interval=0.1"});
    const Population p = initial_population(s, s.model);
    REQUIRE(p.dim() == 3);
    if (row.start == InitKind::Dropped) {
      CHECK(p.r.col(2).minCoeff() >= 0.5 * s.model.cell.W);
      CHECK(init::min_separation(p, s.model.domain.side) >= s.model.cell.W * (1 - 1e-9));  // (i, i+2 of a cell: l0 = W)
    } else {
      CHECK(s.init.roughness == doctest::Approx(0.01e-6));  // D68: a flat start would stay 2D
      CHECK(p.r.col(2).minCoeff() >= 0.5 * s.model.cell.W);
      CHECK(p.r.col(2).maxCoeff() < 0.5 * s.model.cell.W + s.init.roughness);
      CHECK(p.r.col(2).maxCoeff() > 0.5 * s.model.cell.W);
    }
    Simulation sim(s.model, p, s.seed, 1);
    const auto terms = sim.force_terms();
    for (const char* name : {"Substratum", "SurfaceTension", "SegmentContact"})
      CHECK(std::find(terms.begin(), terms.end(), name) != terms.end());
    CHECK((std::find(terms.begin(), terms.end(), "ActiveFollowing") != terms.end()) == (row.F_max_pN > 0));
    REQUIRE_NOTHROW(sim.advance_to(1.0));
    CHECK(sim.time() == 1.0);
    const Positions& r = sim.population().r;
    CHECK(r.allFinite());
    CHECK(r.col(2).minCoeff() > 0.4 * s.model.cell.W);  // none pushed through the substratum
  }
}

TEST_CASE("init.kind = dropped needs model.dim = 3; a 3D frame needs model.dim = 3") {
  CHECK(test::contains(test::error_of([] { parse_scenario("[init]\nkind = \"dropped\"\ncells = 10\n", "x.toml"); }),
                       "x.toml: init.kind: \"dropped\" needs model.dim = 3"));
  CHECK(test::error_of([] { parse_scenario("[model]\ndim = 4\n", "x.toml"); }) ==
        "x.toml: model.dim: 4 is out of range; allowed: 2 .. 3");
}

namespace {
// Thesis 2.3's two-cell collision for one geometry: cell 1 heads at `angle` into the middle of cell
// 0 (its leading particle 0.1 um below cell 0's axis), both on the substratum; C_t2 after T.
// jitter > 0: each particle starts up to `jitter` above W/2 (uniform; within d_e it still touches).
double collision_stability(ModelParams m, double angle, double T, bool three_d, double* zmax = nullptr,
                           double jitter = 0) {
  if (three_d) m.law_values[dim_key::dim] = 3;
  const CellParams& c = m.cell;
  Population p;
  p.resize(2, c.N);
  const double mid = -0.5 * (c.N - 1) * c.l0();
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), head(mid, -0.1e-6 - c.W);
  for (int i = 0; i < c.N; ++i) {
    p.r.row(i) = Eigen::RowVector2d(-i * c.l0(), 0);
    p.r.row(c.N + i) = (head - i * c.l0() * u).transpose();
  }
  if (three_d) p = init::on_substratum(p, c.W);
  Rng rng(7);
  if (three_d)
    for (Eigen::Index i = 0; i < p.r.rows(); ++i) p.r(i, 2) += rng.uniform(0, jitter);
  auto pole = [&](const Population& q, int k) {
    const Eigen::Vector2d o(q.r(k * c.N, 0) - q.r(k * c.N + c.N - 1, 0), q.r(k * c.N, 1) - q.r(k * c.N + c.N - 1, 1));
    return Eigen::Vector2d(o.normalized());
  };
  Simulation sim(m, p, 1, 1);
  sim.advance_to(T);
  double C = 0;
  for (int k = 0; k < 2; ++k) {
    const double cs = pole(p, k).dot(pole(sim.population(), k));
    C += 0.5 * (2 * cs * cs - 1);
  }
  if (zmax) *zmax = three_d ? sim.population().r.col(2).maxCoeff() : 0;
  return C;
}
}  // namespace

TEST_CASE("two rigid cells colliding on the substratum: the same orientational stability in 2D and 3D (6.3, Fig 6.1C)") {
  // Very rigid and rigid cells (k^a = 1e-15, 1e-16 N*m), Table 2.1 otherwise, collisions at 30, 60
  // and 90 degrees for 90 s (6 um of gliding: the collision is over). Started exactly at z = W/2,
  // every force stays in the plane: the 3D run is the 2D one (1e-12). Started rough (each particle
  // up to 0.02 um above W/2, inside d_e), the contacts push out of the plane too; tolerance 0.05 in
  // C_t2 per collision (C_t2 spans -1 .. 1; Fig 6.1C's 2D and 3D points for rigid cells differ by
  // about that).
  ModelParams m = test::open_plane("dopri5");
  for (double k_a : {1e-15, 1e-16}) {
    m.cell.k_a = k_a;
    for (double deg : {30.0, 60.0, 90.0}) {
      CAPTURE(k_a);
      CAPTURE(deg);
      double zmax = 0;
      const double c2 = collision_stability(m, deg * M_PI / 180, 90, false);
      const double flat = collision_stability(m, deg * M_PI / 180, 90, true);
      const double c3 = collision_stability(m, deg * M_PI / 180, 90, true, &zmax, 0.02e-6);
      MESSAGE("k^a " << k_a << ", " << deg << " deg: C_t2 2D " << c2 << ", 3D flat " << flat << ", 3D rough " << c3
                     << ", highest particle " << zmax * 1e6 << " um");
      CHECK(c2 < 0.999);  // the collision turned a cell: the comparison is not of two free cells
      CHECK(std::abs(flat - c2) <= 1e-12);
      CHECK(std::abs(c3 - c2) <= 0.05);
    }
  }
}

TEST_CASE("an H5MD 3D frame starts a model.dim = 3 run as it is and is refused with model.dim = 2 (D65)") {
  const test::Scratch dir("myxo_test_chapter6_");
  const std::string path = dir("frame3d.h5");
  ModelParams m = open_3d();
  m.domain.periodic = true;
  m.domain.side = 20 * um;
  Rng rng(5);
  Population p = init::dropped(m.cell, 6, m.domain.side, 8 * um, rng);
  Simulation sim(m, p, 1, 1);
  const Frame f = sim.frame(true, true);
  test::write_trajectory(path, f, m.domain.side);
  const std::string toml = "[domain]\nside = 20\n[init]\nkind = \"h5md\"\ncells = 6\nfile = \"" + path + "\"\n";
  const Scenario s2 = parse_scenario(toml, "x.toml");
  CHECK(test::contains(test::error_of([&] { initial_population(s2, s2.model); }), "the frame is 3D; set model.dim = 3"));
  const Scenario s3 = parse_scenario("[model]\ndim = 3\n" + toml, "x.toml");
  const Population q = initial_population(s3, s3.model);
  CHECK(q.dim() == 3);
  CHECK(q.r == sim.population().r);
}

TEST_CASE("3D: cell_velocity holds the last evaluation's biofilm membership: the velocity of the terms within "
          "cells there, no engine on a cell outside the biofilm, none before any evaluation") {
  const ModelParams m = open_3d();
  Population p;
  p.resize(2, m.cell.N, 3);
  place(p, 0, 0, 0, 0.25 * um);     // on the substratum: in the biofilm
  place(p, 1, 0, 5 * um, 3.0 * um);  // 3 um up, alone: outside it (surface tension, no engine)
  p.restricted.assign(static_cast<size_t>(p.particles()), 0);
  Model model(m);
  Positions v, vc;
  CHECK_FALSE(model.cell_velocity(p, p.r, vc));  // no membership yet
  model.velocity(p, p.r, v);
  REQUIRE(model.cell_velocity(p, p.r, vc));
  // Cell 0 touches no other cell: the terms within it are all that acts but its own segments i,
  // i + 2, which l0 = W puts 1 ulp inside W of each other (a contact of 1e-22 m), so the two
  // agree to rounding; cell 1 differs by the surface tension, which is not a term within cells.
  const double tol = 1e-9 * m.cell.v_b;
  for (int i = 0; i < p.N; ++i)
    for (int k = 0; k < 3; ++k) CHECK(std::abs(vc(i, k) - v(i, k)) <= tol);
  CHECK(vc.row(0).norm() == doctest::Approx(m.cell.v_b).epsilon(1e-6));  // its engine: F^e / N per particle
  for (int i = p.N; i < 2 * p.N; ++i) {
    CHECK(std::abs(vc(i, 0) - v(i, 0)) <= tol);
    CHECK(std::abs(vc(i, 1) - v(i, 1)) <= tol);
    CHECK(vc(i, 2) > v(i, 2) + 1e3 * tol);  // the surface tension pulls the lifted cell down, only in v
    CHECK(std::abs(vc(i, 0)) <= tol);        // and no engine
  }
  // Held: cell 1 moved onto the substratum gets its engine only once velocity() has run there.
  Positions r = p.r;
  for (int i = p.N; i < 2 * p.N; ++i) r(i, 2) = 0.25 * um;
  Positions held, fresh, now;
  REQUIRE(model.cell_velocity(p, r, held));
  CHECK(held.row(p.N).norm() <= tol);
  model.velocity(p, r, fresh);
  REQUIRE(model.cell_velocity(p, r, now));
  CHECK(now.row(p.N).norm() == doctest::Approx(m.cell.v_b).epsilon(1e-6));
}
