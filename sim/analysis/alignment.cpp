#include <cmath>
#include <complex>
#include <stdexcept>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

void orientation(const Frame& f, int c, Orientation def, double& ox, double& oy) {
  const int N = f.N, d = f.dims;
  const int k = f.direction[c];
  const double* r = f.position.data() + static_cast<size_t>(c) * N * d;
  // Leading particle is 0 when k^e = +1.
  int lead = k > 0 ? 0 : N - 1, back = k > 0 ? N - 1 : 0;
  if (def == Orientation::LeadingSegment) back = k > 0 ? 1 : N - 2;
  ox = r[lead * d] - r[back * d];
  oy = r[lead * d + 1] - r[back * d + 1];
  const double len = std::hypot(ox, oy);
  if (len > 0) {
    ox /= len;
    oy /= len;
  }
}

double alignment(const Frame& f, Orientation def) {
  const int M = f.cells();
  if (M < 2) return 1.0;
  std::complex<double> z = 0;
  for (int c = 0; c < M; ++c) {
    double ox, oy;
    orientation(f, c, def, ox, oy);
    // e^{2 i theta} = (cos^2 - sin^2) + i 2 sin cos for a unit vector.
    z += std::complex<double>(ox * ox - oy * oy, 2 * ox * oy);
  }
  return (std::norm(z) - M) / (static_cast<double>(M) * (M - 1));
}

double mean_speed(const Frame& f) {
  if (f.velocity.size() != f.position.size()) throw std::invalid_argument("mean_speed: frame has no velocities");
  const int M = f.cells(), N = f.N, d = f.dims;
  if (M == 0) return 0;
  double sum = 0;
  for (int c = 0; c < M; ++c) {
    double cs = 0;
    for (int i = 0; i < N; ++i) {
      const double* v = f.velocity.data() + (static_cast<size_t>(c) * N + i) * d;
      cs += std::hypot(v[0], v[1]);
    }
    sum += cs / N;
  }
  return sum / M;
}

}  // namespace myxo::analysis
