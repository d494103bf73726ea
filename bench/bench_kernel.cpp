// Cost of one right-hand-side evaluation (Model::velocity) on a Chapter 2 population (issue 12;
// run on demand, not a test). The population is Movie 2.6's density (5e6 cm^-2, periodic,
// Table 2.1 cells, contacts and the bending limiter on) after `settle` simulated seconds, so the
// contacts are those of a running scene. Printed: the median over repeats of wall ns per particle
// per evaluation, and the ratio to the first thread count.
//
// Usage: bench_kernel [cells=500] [evaluations=200] [repeats=5] [threads=1,2] [stretch_um=0]
//                     [settle_s=2]
//   stretch_um > 0: one particle of cell 0 moved that far along x after settling (the stretched
//   spring of an integrator's trial stage); the cost is then printed against the unmoved state.
//   threads "1": one thread count (valgrind --tool=callgrind: instructions / evaluations,
//   subtract a run with evaluations=0 for the set-up).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/model.hpp"
#include "myxo/simulation.hpp"

#include "bench_support.hpp"

using namespace myxo;
using myxo::bench::median;
using myxo::bench::chapter2;

namespace {
// Median wall ns per particle per evaluation of Model::velocity at r.
double cost(Model& model, const Population& pop, const Positions& r, int evals, int repeats, int threads) {
  omp_set_num_threads(threads);
  Positions v;
  model.velocity(pop, r, v);  // warm-up, allocations
  std::vector<double> ns;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int e = 0; e < evals; ++e) model.velocity(pop, r, v);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ns.push_back(wall * 1e9 / (double(evals) * double(r.rows())));
  }
  return median(ns);
}
}  // namespace

int main(int argc, char** argv) {
  const int cells = argc > 1 ? std::atoi(argv[1]) : 500;
  const int evals = argc > 2 ? std::atoi(argv[2]) : 200;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  std::vector<int> threads;
  {
    std::stringstream ss(argc > 4 ? argv[4] : "1,2");
    for (std::string t; std::getline(ss, t, ',');) threads.push_back(std::atoi(t.c_str()));
  }
  const double stretch = argc > 5 ? std::atof(argv[5]) * 1e-6 : 0.0;
  const double settle = argc > 6 ? std::atof(argv[6]) : 2.0;

  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ModelParams m = chapter2(cells);
  Rng rng(42);
  Simulation sim(m, init::random(m.cell, cells, m.domain.side, false, rng), 7, threads.front());
  if (settle > 0) sim.advance_to(settle);
  const Population& pop = sim.population();
  Model model(m);
  {
    Positions v;
    model.velocity(pop, pop.r, v);
    const double segments = double(pop.cells()) * (pop.N - 1);
    std::printf("Verlet list: %.2f candidate pairs per segment (%zu pairs, %d segments)\n",
                double(model.neighbour_list().pairs()) / segments, model.neighbour_list().pairs(), int(segments));
  }
  std::printf("%8s %8s %8s %10s %14s %8s\n", "cells", "threads", "stretch", "evals", "ns/particle", "ratio");
  std::vector<double> base;
  for (int th : threads) {
    const double c = cost(model, pop, pop.r, evals, repeats, th);
    base.push_back(c);
    std::printf("%8d %8d %8.0f %10d %14.1f %8.2f\n", cells, th, 0.0, evals, c, base.front() / c);
  }
  if (stretch > 0) {
    Positions r = pop.r;
    r(pop.N / 2, 0) += stretch;
    for (size_t k = 0; k < threads.size(); ++k) {
      const double c = cost(model, pop, r, std::max(1, evals / 10), repeats, threads[k]);  // may be far dearer
      std::printf("%8d %8d %8.0f %10d %14.1f %8.2f  (stretched / unmoved)\n", cells, threads[k], stretch * 1e6, evals,
                  c, c / base[k]);
    }
  }
}
