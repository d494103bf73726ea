// Rotating aggregates (thesis 5.3 "stable rotating circular aggregates", "rotate as a rigid body"):
// the milling order of each cluster and which clusters turn (docs/MODEL.md D77).
#include <cmath>
#include <stdexcept>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

namespace {

// Minimum-image shift of x relative to ref along axis k of a periodic frame (0 when open).
double image(const Frame& f, double x, double ref, int k) {
  if (!f.periodic || !(f.box[k] > 0)) return x;
  return x - f.box[k] * std::round((x - ref) / f.box[k]);
}

}  // namespace

std::vector<double> milling_order(const Frame& f, const Clusters& cl) {
  if (f.velocity.size() != f.position.size())
    throw std::invalid_argument("milling_order: the frame has no velocities");
  if (cl.label.size() != static_cast<size_t>(f.cells()))
    throw std::invalid_argument("milling_order: the clusters are not of this frame");
  const int N = f.N, d = f.dims, K = cl.count;
  // Pass 1: a reference point per cluster (particle 0 of its first cell) and the centroid of the
  // cluster's particles, each brought next to the reference by the minimum image.
  std::vector<double> ref(2 * static_cast<size_t>(K), 0), sum(2 * static_cast<size_t>(K), 0);
  std::vector<char> seen(static_cast<size_t>(K), 0);
  std::vector<long> count(static_cast<size_t>(K), 0);
  auto pos = [&](int p, int k) { return f.position[static_cast<size_t>(p) * d + k]; };
  auto vel = [&](int p, int k) { return f.velocity[static_cast<size_t>(p) * d + k]; };
  for (int c = 0; c < f.cells(); ++c) {
    const int l = cl.label[static_cast<size_t>(c)];
    if (l < 0) continue;
    const size_t L = static_cast<size_t>(l);
    if (!seen[L]) {
      seen[L] = 1;
      ref[2 * L] = pos(c * N, 0);
      ref[2 * L + 1] = pos(c * N, 1);
    }
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < 2; ++k) sum[2 * L + k] += image(f, pos(c * N + i, k), ref[2 * L + k], k);
    count[L] += N;
  }
  // Pass 2: |sum (r - R) x v| / sum |r - R| |v| over the cluster's particles (substrate plane).
  std::vector<double> num(static_cast<size_t>(K), 0), den(static_cast<size_t>(K), 0);
  for (int c = 0; c < f.cells(); ++c) {
    const int l = cl.label[static_cast<size_t>(c)];
    if (l < 0) continue;
    const size_t L = static_cast<size_t>(l);
    const double Rx = sum[2 * L] / count[L], Ry = sum[2 * L + 1] / count[L];
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      const double x = image(f, pos(p, 0), ref[2 * L], 0) - Rx, y = image(f, pos(p, 1), ref[2 * L + 1], 1) - Ry;
      const double vx = vel(p, 0), vy = vel(p, 1);
      num[L] += x * vy - y * vx;
      den[L] += std::hypot(x, y) * std::hypot(vx, vy);
    }
  }
  std::vector<double> order(static_cast<size_t>(K), 0);
  for (size_t L = 0; L < order.size(); ++L) order[L] = den[L] > 0 ? std::abs(num[L]) / den[L] : 0.0;
  return order;
}

Rotation find_rotating(const Frame& f, const Clusters& cl, const RotationOptions& opt) {
  const std::vector<double> order = milling_order(f, cl);
  Rotation r;
  int cells = 0;
  for (size_t L = 0; L < order.size(); ++L) {
    if (cl.size[L] < opt.min_cells || order[L] < opt.min_order) continue;
    ++r.aggregates;
    cells += cl.size[L];
  }
  r.rotating_fraction = f.cells() > 0 ? static_cast<double>(cells) / f.cells() : 0.0;
  return r;
}

Rotation find_rotating(const Frame& f, const RotationOptions& opt) {
  return find_rotating(f, find_clusters(f, opt.contact), opt);
}

}  // namespace myxo::analysis
