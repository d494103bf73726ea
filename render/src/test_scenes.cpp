#include <algorithm>
#include <cmath>
#include <random>

#include "myxo/render_testing.hpp"
#include "myxo/units.hpp"

namespace myxo::render::testing {
namespace {
constexpr double um = units::um, um_min = units::um_per_min;

void add_cell(Frame& f, const double* xy, double speed, int8_t dir, int32_t cluster) {
  for (int i = 0; i < f.N; ++i) {
    f.position.push_back(xy[2 * i]);
    f.position.push_back(xy[2 * i + 1]);
    // velocity along the cell axis, towards the leading pole
    int j = std::min(i + 1, f.N - 1), k = std::max(i - 1, 0);
    double dx = xy[2 * j] - xy[2 * k], dy = xy[2 * j + 1] - xy[2 * k + 1], n = std::hypot(dx, dy);
    double s = (dir > 0 ? -1.0 : 1.0) * speed / n;
    f.velocity.push_back(s * dx);
    f.velocity.push_back(s * dy);
  }
  f.direction.push_back(dir);
  f.cluster.push_back(cluster);
}
}  // namespace

Frame three_cells(bool periodic) {
  Frame f;
  f.time = 5400;
  f.N = 10;
  f.dims = 2;
  f.periodic = periodic;
  f.box[0] = 30 * um;
  f.box[1] = 20 * um;
  f.width = 0.5 * um;
  double xy[20];
  for (int i = 0; i < 10; ++i) { xy[2 * i] = (6 + 0.5 * i) * um; xy[2 * i + 1] = 6 * um; }
  add_cell(f, xy, 1 * um_min, +1, -1);
  for (int i = 0; i < 10; ++i) {
    double a = -0.6 + 1.2 * i / 9.0, r = 3.5;  // arc of radius 3.5 um
    xy[2 * i] = (15 + r * std::sin(a)) * um;
    xy[2 * i + 1] = (12 + r * std::cos(a)) * um;
  }
  add_cell(f, xy, 7 * um_min, -1, 3);
  for (int i = 0; i < 10; ++i) { xy[2 * i] = (27.5 + 0.5 * i) * um; xy[2 * i + 1] = 10 * um; }
  add_cell(f, xy, 4 * um_min, +1, 3);
  for (int c = 0; c < 3; ++c)
    for (int s = 0; s < 9; ++s) f.segment_energy.push_back(1e-21 * std::pow(10.0, 3.0 * (c * 9 + s) / 26.0));
  return f;
}

Frame random_scene(int cells, int N, uint64_t seed) {
  Frame f;
  f.N = N;
  f.dims = 2;
  f.periodic = true;
  f.width = 0.5 * um;
  const double l0 = 0.5 * um, area = cells * (N - 1) * l0 * f.width / 0.3;
  f.box[0] = f.box[1] = std::sqrt(area);
  f.time = 3600;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> xy(2 * static_cast<size_t>(N));
  for (int c = 0; c < cells; ++c) {
    double x = u(rng) * f.box[0], y = u(rng) * f.box[1], a = u(rng) * 2 * M_PI, bend = (u(rng) - 0.5) * 0.3;
    for (int i = 0; i < N; ++i) {
      xy[2 * static_cast<size_t>(i)] = x;
      xy[2 * static_cast<size_t>(i) + 1] = y;
      x += l0 * std::cos(a);
      y += l0 * std::sin(a);
      a += bend;
    }
    add_cell(f, xy.data(), u(rng) * 8 * um_min, u(rng) < 0.5 ? 1 : -1, u(rng) < 0.4 ? -1 : static_cast<int32_t>(u(rng) * 50));
  }
  for (int k = 0; k < cells * (N - 1); ++k) f.segment_energy.push_back(1e-21 * std::pow(10.0, 3 * u(rng)));
  return f;
}

}  // namespace myxo::render::testing
