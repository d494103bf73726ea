// Cell speed from displacements between two frames (thesis 4.2 "average cell speed").
#include <cmath>
#include <stdexcept>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

std::vector<double> cell_speeds_from_displacement(const Frame& a, const Frame& b) {
  if (a.N != b.N || a.dims != b.dims || a.position.size() != b.position.size())
    throw std::invalid_argument("cell_speeds_from_displacement: frames hold different cells");
  const double dt = b.time - a.time;
  if (!(dt > 0)) throw std::invalid_argument("cell_speeds_from_displacement: frame times must increase");
  const int M = a.cells(), N = a.N, d = a.dims;
  std::vector<double> speed(static_cast<size_t>(M), 0.0);
  for (int c = 0; c < M; ++c) {
    const double* ra = a.position.data() + static_cast<size_t>(c) * N * d;
    const double* rb = b.position.data() + static_cast<size_t>(c) * N * d;
    // Whole-cell shift: the writer moves a cell by box multiples so that particle 0 is in [0, box).
    // 3D: the speed on the substrate plane (x, y), like every measure of a 3D frame.
    double shift[2] = {0, 0};
    if (a.periodic) {
      for (int k = 0; k < 2; ++k) {
        const double L = a.box[k];
        if (L > 0) shift[k] = L * std::round((rb[k] - ra[k]) / L);
      }
    }
    double sum = 0;
    for (int i = 0; i < N; ++i) {
      double s2 = 0;
      for (int k = 0; k < 2; ++k) {
        const double dx = rb[i * d + k] - ra[i * d + k] - shift[k];
        s2 += dx * dx;
      }
      sum += std::sqrt(s2);
    }
    speed[static_cast<size_t>(c)] = sum / N / dt;
  }
  return speed;
}

double mean_speed_from_displacement(const Frame& a, const Frame& b) {
  const std::vector<double> s = cell_speeds_from_displacement(a, b);
  if (s.empty()) return 0;
  double sum = 0;
  for (double v : s) sum += v;
  return sum / static_cast<double>(s.size());
}

}  // namespace myxo::analysis
