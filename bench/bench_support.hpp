#pragma once
// Helpers shared by the benchmarks.
#include <algorithm>
#include <cmath>
#include <vector>

#include "myxo/params.hpp"

namespace myxo::bench {

// Median of the samples (the upper one of an even count).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Movie 2.6's population density (5e6 cm^-2) in a periodic square for `cells` Table 2.1 cells
// (rigid k^a = 1e-15 N*m, contacts and the bending limiter on).
inline ModelParams chapter2(int cells) {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = std::sqrt(cells / 5e10);
  return m;
}

}  // namespace myxo::bench
