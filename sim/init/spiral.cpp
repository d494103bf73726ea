// The spirally arranged aggregate of thesis 5.3 ("all cells in a population are arranged spirally
// to form a circular aggregate", Movies 5.16-5.19, 6.4-6.11): docs/MODEL.md D32.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/segment.hpp"

namespace myxo::init {

namespace {
// The smallest distance between segments of different cells (minimum image when box > 0). A cell
// bent to the arm has segments i, i+2 closer than W = l0 on its inner side, which is its shape and
// not an overlap (the contacts skip them, D23), so min_separation's same-cell rule does not apply.
double min_separation_between_cells(const Population& pop, double W, double box) {
  NeighbourGrid grid;
  grid.build(pop, pop.r, W, box);  // every pair closer than W is a candidate
  const int N = pop.N, spc = N - 1;
  double best = std::numeric_limits<double>::infinity();
  for (int s = 0; s < pop.cells() * spc; ++s) {
    const int cs = s / spc, ps = cs * N + s % spc;
    grid.for_each_near(s, [&](int q) {
      const int cq = q / spc, pq = cq * N + q % spc;
      if (cq <= cs) return;
      const Eigen::Vector2d a1 = pop.r.row(ps), b1 = pop.r.row(ps + 1);
      const Eigen::Vector2d shift = periodic_shift(a1, pop.r.row(pq).transpose(), box);
      const ClosestPoints cp = closest_points(a1, b1, pop.r.row(pq).transpose() + shift, pop.r.row(pq + 1).transpose() + shift);
      best = std::min(best, std::sqrt(cp.dist2));
    });
  }
  return best;
}
}  // namespace

Population spiral(const CellParams& cell, int cells, double box, bool periodic) {
  const int N = cell.N;
  const double l0 = cell.l0(), W = cell.W;
  const double r0 = cell.L;               // the hole at the centre: one cell length
  const double pitch = kSpiralArmSpacing * W;  // radial distance between neighbouring turns
  const double b = pitch / (2 * M_PI);    // r(theta) = r0 + b theta
  const double span = (N - 1) * l0, step = span + W + kSpiralPoleGap;  // arc length per cell
  // Arc length s(theta) tabulated finely (ds = sqrt(r^2 + b^2) dtheta), inverted by walking it.
  const double total = cells * step;
  std::vector<double> th{0.0}, s{0.0};
  const double dth = 1e-3 * l0 / r0;
  while (s.back() < total) {
    const double t = th.back(), r = r0 + b * (t + 0.5 * dth);
    th.push_back(t + dth);
    s.push_back(s.back() + std::sqrt(r * r + b * b) * dth);
  }
  const double R = r0 + b * th.back();
  if (periodic && 2 * (R + W) > box)
    throw std::runtime_error("spiral: " + std::to_string(cells) + " cells make an aggregate " +
                             std::to_string(2 * R * 1e6) + " um across, more than the " +
                             std::to_string(box * 1e6) + " um box");
  const Eigen::Vector2d centre = periodic ? Eigen::Vector2d(0.5 * box, 0.5 * box) : Eigen::Vector2d::Zero();
  size_t k = 0;
  auto at_arc = [&](double target) {  // the point of the spiral at arc length target
    while (k + 1 < s.size() && s[k + 1] < target) ++k;
    const double f = (target - s[k]) / (s[k + 1] - s[k]), t = th[k] + f * (th[k + 1] - th[k]);
    const double r = r0 + b * t;
    return Eigen::Vector2d(centre + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
  };
  Population pop;
  pop.resize(cells, N);
  for (int c = 0; c < cells; ++c) {
    for (int i = 0; i < N; ++i) pop.r.row(c * N + i) = at_arc(c * step + i * l0);
    pop.ke[c] = 1;  // particle 0, the inner end, leads: every cell heads inwards along the arm
  }
  if (min_separation_between_cells(pop, W, periodic ? box : 0.0) < W * (1 - 1e-9))
    throw std::runtime_error("spiral: the arrangement overlaps (segments closer than W)");
  return pop;
}

}  // namespace myxo::init
