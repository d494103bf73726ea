// Integrator comparison (run on demand, not a test): dopri5 vs rosenbrock on four
// Chapter 2 scenes, for atol in {2.5e-9 .. 2.5e-12} m:
//   (a) one flailing rear-engine cell, k^a = 5e-18 N*m, open plane
//   (b) a two-cell collision (init::two_random in a 3 um square), open plane
//   (c) 500 rigid cells, Movie 2.6: k^a = 1e-15, periodic 100 um, random, reversals on
//   (d) as (c) with k^a = 2e-17 (Movie 2.7)
//   (e) only if asked for: (c) without contacts and reversals (what contacts cost)
// Each run: `sim_seconds` (60) simulated s; wall time is the median of `repeats`;
// accepted/rejected/rhs counts of the whole run. Error: positions at a short
// horizon (10 s flailing, 30 s collision, 5 s populations: trajectories are chaotic) against
// dopri5 at atol 2.5e-13, max and RMS over particles, in um (minimum image).
// In populations a reversal fires at the end of the first accepted step after it
// is due, so its time depends on the step sequence: "max_norev" leaves out cells
// that reversed before the horizon in either run.
// Usage: bench_integrators [repeats=3] [sim_seconds=60] [csv=bench_integrators.csv] [threads=1] [scenes=abcd]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/simulation.hpp"

#include "bench_support.hpp"

using namespace myxo;
using myxo::bench::median;

namespace {
struct Scene {
  std::string name;
  ModelParams model;
  Population initial;
  double error_horizon;
};

Scene scene(char which) {
  Scene s;
  ModelParams& m = s.model;
  switch (which) {
    case 'a':
      m.cell.k_a = 5e-18;
      m.cell.engine = EngineKind::Rear;
      m.domain.periodic = false;
      m.reversal.enabled = false;
      s.name = "a_flailing_rear";
      s.initial = init::straight(m.cell, 0.1, 0.0);
      s.error_horizon = 10;
      break;
    case 'b': {
      m.domain.periodic = false;
      m.reversal.enabled = false;
      s.name = "b_two_cell_collision";
      Rng rng(2);  // they touch from ~12 s, closest (0.42 um) at ~17 s
      s.initial = init::two_random(m.cell, 3e-6, rng);
      s.error_horizon = 30;
      break;
    }
    default: {
      m.cell.k_a = which == 'd' ? 2e-17 : 1e-15;
      m.domain.periodic = true;
      m.domain.side = 100e-6;
      m.reversal.enabled = true;
      s.name = which == 'c' ? "c_500_rigid" : which == 'd' ? "d_500_flexible" : "e_500_rigid_nocontact";
      if (which == 'e') m.contacts = m.bending_limiter = m.reversal.enabled = false;
      Rng rng(42);
      s.initial = init::random(m.cell, 500, m.domain.side, false, rng);
      s.error_horizon = 5;
    }
  }
  return s;
}

struct Run {
  RunStats stats;
  Population at_horizon;
  double wall = 0;
  bool failed = false;
  std::string what;
};

Run run(const Scene& sc, const std::string& integrator, double atol, double t_end, int threads) {
  ModelParams m = sc.model;
  m.solver.integrator = integrator;
  m.solver.atol = atol;
  Run r;
  try {
    Simulation sim(m, sc.initial, 7, threads);
    const auto t0 = std::chrono::steady_clock::now();
    sim.advance_to(std::min(sc.error_horizon, t_end));
    r.at_horizon = sim.population();
    if (t_end > sc.error_horizon) sim.advance_to(t_end);
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.stats = sim.stats();
  } catch (const std::exception& e) {
    r.failed = true;
    r.what = e.what();
  }
  return r;
}

struct Error {
  double max = NAN, rms = NAN, max_norev = NAN;
};

Error error(const Population& a, const Population& ref, double box) {
  Error e{0, 0, 0};
  double sum = 0;
  for (int p = 0; p < ref.particles(); ++p) {
    Eigen::Vector2d d = a.r.row(p) - ref.r.row(p);
    if (box > 0)
      for (int k = 0; k < 2; ++k) d[k] -= box * std::round(d[k] / box);
    const double n = d.norm() * 1e6;
    const int c = p / ref.N;
    e.max = std::max(e.max, n);
    if (a.t_last_reversal[c] <= 0 && ref.t_last_reversal[c] <= 0) e.max_norev = std::max(e.max_norev, n);
    sum += n * n;
  }
  e.rms = std::sqrt(sum / ref.particles());
  return e;
}
}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const double sim_seconds = argc > 2 ? std::atof(argv[2]) : 60.0;
  const std::string csv_path = argc > 3 ? argv[3] : "bench_integrators.csv";
  const int threads = argc > 4 ? std::atoi(argv[4]) : 1;
  const std::string scenes = argc > 5 ? argv[5] : "abcd";
  FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (!csv) {
    std::perror(csv_path.c_str());
    return 1;
  }
  std::fprintf(csv, "scene,integrator,atol,wall_s,accepted,rejected,rhs,err_max_um,err_rms_um,err_max_norev_um,horizon_s\n");
  std::printf("%-22s %-10s %8s %9s %8s %7s %9s %10s %10s %10s\n", "scene", "integrator", "atol", "wall_s", "accepted",
              "rejected", "rhs", "errmax_um", "errrms_um", "max_norev");
  for (char which : scenes) {
    const Scene sc = scene(which);
    const double box = sc.model.domain.periodic ? sc.model.domain.side : 0.0;
    const Run ref = run(sc, "dopri5", 2.5e-13, sc.error_horizon, threads);
    if (ref.failed) {
      std::printf("%s: reference failed: %s\n", sc.name.c_str(), ref.what.c_str());
      continue;
    }
    for (const char* integrator : {"dopri5", "rosenbrock"}) {
      for (double atol : {2.5e-9, 2.5e-10, 2.5e-11, 2.5e-12}) {
        std::vector<double> walls;
        Run r;
        for (int k = 0; k < repeats; ++k) {
          r = run(sc, integrator, atol, sim_seconds, threads);
          if (r.failed) break;
          walls.push_back(r.wall);
        }
        if (r.failed) {
          std::printf("%-22s %-10s %8.1e FAILED: %s\n", sc.name.c_str(), integrator, atol, r.what.c_str());
          std::fprintf(csv, "%s,%s,%g,,,,,,,,%g\n", sc.name.c_str(), integrator, atol, sc.error_horizon);
          continue;
        }
        const Error e = error(r.at_horizon, ref.at_horizon, box);
        const double wall = median(walls);
        std::printf("%-22s %-10s %8.1e %9.3f %8ld %7ld %9ld %10.3e %10.3e %10.3e\n", sc.name.c_str(), integrator,
                    atol, wall, r.stats.accepted, r.stats.rejected, r.stats.rhs_evaluations, e.max, e.rms,
                    e.max_norev);
        std::fprintf(csv, "%s,%s,%g,%.4f,%ld,%ld,%ld,%.4e,%.4e,%.4e,%g\n", sc.name.c_str(), integrator, atol, wall,
                     r.stats.accepted, r.stats.rejected, r.stats.rhs_evaluations, e.max, e.rms, e.max_norev,
                     sc.error_horizon);
        std::fflush(stdout);
      }
    }
  }
  std::fclose(csv);
  std::printf("wrote %s\n", csv_path.c_str());
}
