// Simulation throughput at Chapter 2 parameters (run on demand, not a test).
// Prints accepted steps per second and particle-steps per second for 500 and
// 5000 cells (median of repeats), and the wall time of Movie 2.6's first
// simulated 10 minutes. Usage: bench_sim [repeats=3] [sim_seconds=20] [--movie | --only CELLS]
// --only CELLS: one population size, one thread (for callgrind instruction counts).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/simulation.hpp"

#include "bench_support.hpp"

using namespace myxo;
using myxo::bench::median;
using myxo::bench::chapter2;

int main(int argc, char** argv) {
  int repeats = argc > 1 ? std::atoi(argv[1]) : 3;
  double sim_seconds = argc > 2 ? std::atof(argv[2]) : 20.0;
  bool movie = argc > 3 && std::strcmp(argv[3], "--movie") == 0;
  const int only = argc > 4 && std::strcmp(argv[3], "--only") == 0 ? std::atoi(argv[4]) : 0;
  std::vector<int> sizes = only ? std::vector<int>{only} : std::vector<int>{500, 5000};
  std::vector<int> thread_counts = only ? std::vector<int>{1} : std::vector<int>{1, 2};
  std::printf("%8s %8s %12s %14s %16s %10s\n", "cells", "threads", "steps", "steps/s", "particle-steps/s", "rhs/step");
  for (int cells : sizes) {
    for (int threads : thread_counts) {
      std::vector<double> sps, psps;
      double rhs_per_step = 0;
      long steps = 0;
      for (int r = 0; r < repeats; ++r) {
        ModelParams m = chapter2(cells);
        Rng rng(42);
        Simulation sim(m, init::random(m.cell, cells, m.domain.side, false, rng), 7, threads);
        sim.advance_to(1.0);  // warm-up
        const RunStats s0 = sim.stats();
        const auto t0 = std::chrono::steady_clock::now();
        sim.advance_to(1.0 + sim_seconds);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const RunStats s1 = sim.stats();
        steps = s1.accepted - s0.accepted;
        rhs_per_step = double(s1.rhs_evaluations - s0.rhs_evaluations) / steps;
        sps.push_back(steps / wall);
        psps.push_back(steps * double(cells) * m.cell.N / wall);
      }
      std::printf("%8d %8d %12ld %14.1f %16.3e %10.2f\n", cells, threads, steps, median(sps), median(psps),
                  rhs_per_step);
    }
  }
  if (movie) {
    ModelParams m = chapter2(500);
    Rng rng(1);
    Simulation sim(m, init::random(m.cell, 500, m.domain.side, false, rng), 1, 0);
    const auto t0 = std::chrono::steady_clock::now();
    sim.advance_to(600.0);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("Movie 2.6 first 10 simulated min: %.1f s wall, %ld accepted, %ld rejected steps\n", wall,
                sim.stats().accepted, sim.stats().rejected);
  }
}
