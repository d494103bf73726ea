#pragma once
// Fixed scenes for renderer tests, goldens and benchmarks (no simulation needed).
#include <cstdint>

#include "myxo/frame.hpp"

namespace myxo::render::testing {

// Three cells (N=10, W=0.5 um) in a periodic 30 x 20 um box at t = 1:30 h:
// 0: straight, horizontal, slow (1 um/min), leads with particle 0, single (-1);
// 1: curved arc, fast (7 um/min), leads with particle N-1, cluster 3;
// 2: crosses the right edge x = 30 um at y = 10 um (image at x = 0..2 um),
//    4 um/min, leads with particle 0, cluster 3.
// All optional fields filled; segment energies span 1e-21 .. 1e-18 J.
// periodic=false gives the same cells in an open domain.
Frame three_cells(bool periodic = true);

// `cells` random cells of N particles (bond 0.5 um, gentle bends) uniformly in
// a periodic square box sized for area fraction ~0.3, all optional fields set.
Frame random_scene(int cells, int N = 10, uint64_t seed = 1);

}  // namespace myxo::render::testing
