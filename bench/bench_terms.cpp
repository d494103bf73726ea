// Do disabled terms cost anything? (issue 4, item 5; run on demand, not a test.)
// A plain scene, springs + engine + drag only (contacts, bending limiter, reversals and lateral
// restriction off), evaluated two ways:
//   model:   myxo::Model::velocity, the product path (force terms behind a virtual interface,
//            frames, drag with its restriction test, the OpenMP block loop);
//   minimal: one hand-written function of exactly those terms, with no optional-term machinery:
//            the stand-in for a build without the optional terms.
// Both give the same velocities bit for bit (checked). Printed: median wall time per evaluation
// over repeats and the ratio model / minimal; then the same for whole runs (Simulation with
// dopri5 against Dopri5 driving the minimal right-hand side).
//
// Then the 3D model's cost (thesis 6.2): the same population with contacts on, as a 2D scene and
// laid on the substratum as a 3D one (model.dim = 3: Substratum, SurfaceTension and the biofilm
// membership of every evaluation; also without SurfaceTension), per evaluation and per dopri5 step.
//
// Usage: bench_terms [repeats=7] [evaluations=2000] [cells=500] [--only model|minimal|none]
// --only: one variant, one repeat, no runs (for valgrind --tool=callgrind instruction counts;
// "none" is the set-up alone, to subtract).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "myxo/dopri5.hpp"
#include "myxo/init.hpp"
#include "myxo/laws/substratum.hpp"
#include "myxo/laws/surface_tension.hpp"
#include "myxo/model.hpp"
#include "myxo/simulation.hpp"

#include "bench_support.hpp"

using namespace myxo;
using myxo::bench::median;

namespace {

ModelParams plain(int cells) {
  ModelParams m;  // Table 2.1: distributed engine, k^a = 1e-15 N*m, Chapter 2 tangent
  m.domain.periodic = true;
  m.domain.side = std::sqrt(cells / 5e10);  // 5e6 cm^-2
  m.contacts = m.bending_limiter = false;  // no contacts, no limiter (D25: its own switch), no grid
  m.reversal.enabled = false;
  m.restriction.enabled = false;
  return m;
}

// Springs + distributed engine + anisotropic drag, Chapter 2 tangents, in the same order of
// operations as the Model (so the result is bit-identical), nothing else.
void minimal_rhs(const CellParams& cp, const Population& pop, const Positions& r, Positions& F, Positions& t,
                 Positions& v) {
  const int N = pop.N, cells = pop.cells();
  const double kl = cp.k_l, l0 = cp.l0(), ka = cp.k_a, fe = cp.F_e / N;
  const double inv_t = 1.0 / cp.zeta_t(), inv_n = 1.0 / cp.zeta_n();
  for (int c = 0; c < cells; ++c) {
    const int p0 = c * N;
    const double ke = pop.ke[c];
    for (int i = 0; i < N; ++i) {  // tangents
      const int p = p0 + i;
      Eigen::Vector2d dir = Eigen::Vector2d::Zero();
      if (i > 0) dir += r.row(p) - r.row(p - 1);
      if (i + 1 < N) dir += r.row(p + 1) - r.row(p);
      dir *= -ke;
      const double len = dir.norm();
      if (len <= 0) {
        dir = -ke * (r.row(p0 + N - 1) - r.row(p0)).transpose();
        const double l2 = dir.norm();
        dir = l2 > 0 ? Eigen::Vector2d(dir / l2) : Eigen::Vector2d(1, 0);
      } else {
        dir /= len;
      }
      t.row(p) = dir;
      F.row(p).setZero();
    }
    for (int i = 0; i + 1 < N; ++i) {  // linear springs
      const int a = p0 + i;
      const Eigen::Vector2d l = r.row(a + 1) - r.row(a);
      const double len = l.norm();
      if (!(len > 0)) continue;  // never in this scene
      const Eigen::Vector2d f = (kl * (len - l0) / len) * l;
      F.row(a) += f;
      F.row(a + 1) -= f;
    }
    for (int i = 0; i + 2 < N; ++i) {  // angular springs
      const int a = p0 + i;
      const Eigen::Vector2d l1 = r.row(a + 1) - r.row(a);
      const Eigen::Vector2d l2 = r.row(a + 2) - r.row(a + 1);
      const double n1 = l1.squaredNorm(), n2 = l2.squaredNorm();
      if (n1 <= 0 || n2 <= 0) continue;
      const double tau = ka * std::atan2(l1.x() * l2.y() - l1.y() * l2.x(), l1.dot(l2));
      const Eigen::Vector2d fi = (tau / n1) * Eigen::Vector2d(l1.y(), -l1.x());
      const Eigen::Vector2d fk = (tau / n2) * Eigen::Vector2d(l2.y(), -l2.x());
      F.row(a) += fi;
      F.row(a + 2) += fk;
      F.row(a + 1) -= fi + fk;
    }
    for (int p = p0; p < p0 + N; ++p) F.row(p) += fe * t.row(p);  // engine
    for (int p = p0; p < p0 + N; ++p) {                            // drag
      const Eigen::Vector2d tp = t.row(p), np(-tp.y(), tp.x());
      const double ft = tp.dot(F.row(p)), fn = np.dot(F.row(p));
      v.row(p) = (ft * inv_t) * tp + (fn * inv_n) * np;
    }
  }
}

struct MinimalOde final : OdeSystem {
  CellParams cell;
  Population pop;
  Positions F, t;
  void rhs(double, const Positions& y, Positions& dydt) override {
    if (F.rows() != y.rows()) {
      F.resize(y.rows(), 2);
      t.resize(y.rows(), 2);
    }
    if (dydt.rows() != y.rows()) dydt.resize(y.rows(), 2);
    minimal_rhs(cell, pop, y, F, t, dydt);
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The same population with contacts: 2D, 3D on the substratum, 3D without the surface tension.
void dim3_cost(const Population& flat, int repeats, int evals) {
  ModelParams m2 = plain(flat.cells());
  m2.contacts = true;
  ModelParams m3 = m2, m3_bare = m2;
  m3.law_values[dim_key::dim] = 3;
  m3_bare.law_values[dim_key::dim] = 3;
  m3_bare.law_values[surface_key::enabled] = 0;
  const Population lifted = init::on_substratum(flat, m2.cell.W);
  struct Variant {
    const char* name;
    const ModelParams* m;
    const Population* pop;
    std::vector<double> eval, run;
    long steps = 0;
  } vs[] = {{"2D", &m2, &flat, {}, {}}, {"3D", &m3, &lifted, {}, {}}, {"3D, no SurfaceTension", &m3_bare, &lifted, {}, {}}};
  for (int rep = 0; rep < repeats; ++rep)
    for (Variant& v : vs) {  // interleaved: machine load hits all alike
      Model model(*v.m);
      Positions out;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < evals / 4; ++k) model.velocity(*v.pop, v.pop->r, out);
      v.eval.push_back(seconds_since(t0) / (evals / 4));
    }
  const double sim_s = 2.0;
  for (int rep = 0; rep < std::max(1, repeats / 2); ++rep)
    for (Variant& v : vs) {
      Simulation sim(*v.m, *v.pop, 1, 1);
      const auto t0 = std::chrono::steady_clock::now();
      sim.advance_to(sim_s);
      v.run.push_back(seconds_since(t0));
      v.steps = sim.stats().accepted;
    }
  std::printf("\n3D model (contacts on, %d cells, 3D laid at z = W/2):\n", flat.cells());
  std::printf("%-24s %14s %10s %14s %10s %10s\n", "", "rhs (median)", "/ 2D", "run step", "/ 2D", "steps");
  for (const Variant& v : vs) {
    const double step = median(v.run) / std::max(1L, v.steps), step2 = median(vs[0].run) / std::max(1L, vs[0].steps);
    std::printf("%-24s %11.2f us %10.3f %11.2f us %10.3f %10ld\n", v.name, 1e6 * median(v.eval),
                median(v.eval) / median(vs[0].eval), 1e6 * step, step / step2, v.steps);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 7;
  const int evals = argc > 2 ? std::atoi(argv[2]) : 2000;
  const int cells = argc > 3 ? std::atoi(argv[3]) : 500;
  const std::string only = argc > 5 && std::strcmp(argv[4], "--only") == 0 ? argv[5] : "";
  omp_set_num_threads(1);

  const ModelParams m = plain(cells);
  Rng rng(42);
  const Population pop = init::random(m.cell, cells, m.domain.side, false, rng);
  Model model(m);
  Positions v_model(pop.r.rows(), 2), v_min(pop.r.rows(), 2), F(pop.r.rows(), 2), t(pop.r.rows(), 2);
  // A state a little off the rest shape, so every term works.
  Positions r = pop.r;
  Rng jiggle(7);
  for (Eigen::Index i = 0; i < r.rows(); ++i)
    r.row(i) += Eigen::RowVector2d(jiggle.uniform(-1, 1), jiggle.uniform(-1, 1)) * 0.02 * m.cell.l0();

  if (!only.empty()) {  // callgrind: one variant, `evals` evaluations
    if (only == "model")
      for (int k = 0; k < evals; ++k) model.velocity(pop, r, v_model);
    else if (only == "minimal")
      for (int k = 0; k < evals; ++k) minimal_rhs(m.cell, pop, r, F, t, v_min);
    else if (only != "none")
      return std::fprintf(stderr, "--only model|minimal|none\n"), 2;
    std::printf("%s: %d evaluations of %d cells (terms: ", only.c_str(), evals, cells);
    for (const std::string& n : model.term_names()) std::printf("%s ", n.c_str());
    std::printf("+ drag)\n");
    return 0;
  }

  model.velocity(pop, r, v_model);
  minimal_rhs(m.cell, pop, r, F, t, v_min);
  const double diff = (v_model - v_min).cwiseAbs().maxCoeff();
  std::printf("scene: %d cells x %d particles, terms:", cells, m.cell.N);
  for (const std::string& n : model.term_names()) std::printf(" %s", n.c_str());
  std::printf(" + AnisotropicDrag; model - minimal velocity: max |diff| = %g m/s (%s)\n", diff,
              diff == 0 ? "bit-identical" : "DIFFERENT");

  // Right-hand side alone, the two variants interleaved so that machine load hits both alike.
  std::vector<double> tm, tn;
  for (int rep = 0; rep < repeats; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < evals; ++k) model.velocity(pop, r, v_model);
    tm.push_back(seconds_since(t0) / evals);
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < evals; ++k) minimal_rhs(m.cell, pop, r, F, t, v_min);
    tn.push_back(seconds_since(t0) / evals);
  }
  std::printf("%-34s %12s %12s %12s %8s\n", "", "model", "minimal", "model/min", "repeats");
  std::printf("%-34s %10.2f us %10.2f us %12.3f %8d\n", "one rhs evaluation (median)", 1e6 * median(tm),
              1e6 * median(tn), median(tm) / median(tn), repeats);
  std::vector<double> ratios;
  for (int i = 0; i < repeats; ++i) ratios.push_back(tm[i] / tn[i]);
  std::sort(ratios.begin(), ratios.end());
  std::printf("%-34s %12.3f .. %.3f (min .. max over repeats)\n", "  per-repeat ratio", ratios.front(), ratios.back());

  // Whole runs: Simulation (driver checks, wraps) against Dopri5 on the minimal system.
  const double sim_s = 2.0;
  std::vector<double> wm, wn;
  long steps_m = 0, steps_n = 0;
  for (int rep = 0; rep < std::max(1, repeats / 2); ++rep) {
    Simulation sim(m, pop, 1, 1);
    auto t0 = std::chrono::steady_clock::now();
    sim.advance_to(sim_s);
    wm.push_back(seconds_since(t0));
    steps_m = sim.stats().accepted;

    MinimalOde ode;
    ode.cell = m.cell;
    ode.pop = pop;
    wrap_cells_into_box(ode.pop, m.domain.side);
    Dopri5 dp(m.solver.atol, m.max_step(), m.solver.initial_step, m.solver.min_step);
    Positions y = ode.pop.r;
    double tt = 0;
    t0 = std::chrono::steady_clock::now();
    while (tt < sim_s - 1e-12) dp.step(ode, tt, y, sim_s - tt);
    wn.push_back(seconds_since(t0));
    steps_n = dp.stats().accepted;
  }
  std::printf("%-34s %10.3f s  %10.3f s  %12.3f %8zu  (%ld / %ld dopri5 steps, %.0f simulated s)\n",
              "whole run (median)", median(wm), median(wn), median(wm) / median(wn), wm.size(), steps_m, steps_n,
              sim_s);
  dim3_cost(pop, repeats, evals);
  return 0;
}
