// Rotating aggregates (thesis 5.3 "stable rotating circular aggregates", "rotate as a rigid body"):
// the milling order of each cluster and which clusters turn (docs/MODEL.md D77).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "myxo/analysis.hpp"
#include "union_find.hpp"

namespace myxo::analysis {

namespace {

// Minimum-image shift of x relative to ref along axis k of a periodic frame (0 when open).
double image(const Frame& f, double x, double ref, int k) {
  if (!f.periodic || !(f.box[k] > 0)) return x;
  return x - f.box[k] * std::round((x - ref) / f.box[k]);
}

// Per cluster (indexed by label): the milling order, the centroid R of its particles (next to
// its first cell's particle 0, by the minimum image) and their mean distance from R.
struct Milling {
  std::vector<double> order, x, y, radius;
};

Milling milling(const Frame& f, const Clusters& cl) {
  if (f.velocity.size() != f.position.size())
    throw std::invalid_argument("milling_order: the frame has no velocities");
  if (cl.label.size() != static_cast<size_t>(f.cells()))
    throw std::invalid_argument("milling_order: the clusters are not of this frame");
  const int N = f.N, d = f.dims;
  const size_t K = static_cast<size_t>(cl.count);
  // Pass 1: a reference point per cluster (particle 0 of its first cell) and the centroid of the
  // cluster's particles, each brought next to the reference by the minimum image.
  std::vector<double> ref(2 * K, 0), sum(2 * K, 0);
  std::vector<char> seen(K, 0);
  std::vector<long> count(K, 0);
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
  Milling m;
  m.x.assign(K, 0);
  m.y.assign(K, 0);
  for (size_t L = 0; L < K; ++L)
    if (count[L] > 0) {
      m.x[L] = sum[2 * L] / count[L];
      m.y[L] = sum[2 * L + 1] / count[L];
    }
  // Pass 2: |sum (r - R) x v| / sum |r - R| |v| over the cluster's particles (substrate plane).
  std::vector<double> num(K, 0), den(K, 0);
  m.radius.assign(K, 0);
  for (int c = 0; c < f.cells(); ++c) {
    const int l = cl.label[static_cast<size_t>(c)];
    if (l < 0) continue;
    const size_t L = static_cast<size_t>(l);
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      const double x = image(f, pos(p, 0), ref[2 * L], 0) - m.x[L], y = image(f, pos(p, 1), ref[2 * L + 1], 1) - m.y[L];
      const double vx = vel(p, 0), vy = vel(p, 1);
      num[L] += x * vy - y * vx;
      den[L] += std::hypot(x, y) * std::hypot(vx, vy);
      m.radius[L] += std::hypot(x, y);
    }
  }
  m.order.assign(K, 0);
  for (size_t L = 0; L < K; ++L) {
    m.order[L] = den[L] > 0 ? std::abs(num[L]) / den[L] : 0.0;
    if (count[L] > 0) m.radius[L] /= static_cast<double>(count[L]);
  }
  return m;
}

}  // namespace

std::vector<double> milling_order(const Frame& f, const Clusters& cl) { return milling(f, cl).order; }

bool rotation_centre(const Frame& f, int cell, const RotationOptions& opt, double centre[2]) {
  if (f.velocity.size() != f.position.size())
    throw std::invalid_argument("rotation_centre: the frame has no velocities");
  const int N = f.N, d = f.dims;
  auto pos = [&](int p, int k) { return f.position[static_cast<size_t>(p) * d + k]; };
  auto vel = [&](int p, int k) { return f.velocity[static_cast<size_t>(p) * d + k]; };
  const double x0 = pos(cell * N, 0), y0 = pos(cell * N, 1);
  // sum_i |v_i|^2 t_i t_i^T (c - r_i) = 0, i.e. A c = b with A = sum v v^T, b = sum v (v . r),
  // positions relative to particle 0 (minimum image).
  double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0, mx = 0, my = 0;
  for (int i = 0; i < N; ++i) {
    const int p = cell * N + i;
    const double x = image(f, pos(p, 0), x0, 0) - x0, y = image(f, pos(p, 1), y0, 1) - y0;
    const double vx = vel(p, 0), vy = vel(p, 1), vr = vx * x + vy * y;
    a00 += vx * vx;
    a01 += vx * vy;
    a11 += vy * vy;
    b0 += vx * vr;
    b1 += vy * vr;
    mx += x;
    my += y;
  }
  const double T = a00 + a11, det = a00 * a11 - a01 * a01;
  if (!(T > 0) || !(det > 0)) return false;
  const double lmin = det / (0.5 * T + std::sqrt(std::max(0.0, 0.25 * T * T - det)));  // smaller eigenvalue
  if (lmin < opt.min_spread * T) return false;
  const double cx = (a11 * b0 - a01 * b1) / det, cy = (a00 * b1 - a01 * b0) / det;
  if (std::hypot(cx - mx / N, cy - my / N) > opt.max_radius) return false;
  centre[0] = x0 + cx;
  centre[1] = y0 + cy;
  return true;
}

namespace {

// The candidates of the touching groups marked in `split`, with the mean of each candidate's
// centres of rotation (cx, cy). DBSCAN on the cells' centres within one group, eps =
// opt.centre_gap, min_pts = opt.min_cells: a core centre has at least min_cells centres of its
// group within centre_gap (itself included), cores that close are one candidate, and a non-core
// centre joins the lowest core within centre_gap. (Single linkage alone chains the scattered
// centres of a curved stream.) Candidates of at least min_cells cells are labelled, by their
// lowest cell index. A group's centres are unwrapped next to its first one (as milling_order
// unwraps its particles) and their close pairs found by a sort and a sweep along x, not by all
// pairs (a frame of 10,000 rods).
Clusters split_by_centres(const Frame& f, const Clusters& cl, const std::vector<char>& split, const RotationOptions& opt,
                          std::vector<double>& cx, std::vector<double>& cy) {
  struct Centre {
    int cell, group;
    double x, y;
  };
  std::vector<Centre> cen;  // the cells of the marked groups that have a centre, by cell index
  std::vector<double> ref(2 * static_cast<size_t>(cl.count), 0);
  std::vector<char> seen(static_cast<size_t>(cl.count), 0);
  for (int c = 0; c < f.cells(); ++c) {
    const int l = cl.label[static_cast<size_t>(c)];
    double x[2];
    if (l < 0 || !split[static_cast<size_t>(l)] || !rotation_centre(f, c, opt, x)) continue;
    const size_t L = static_cast<size_t>(l);
    if (!seen[L]) {
      seen[L] = 1;
      ref[2 * L] = x[0];
      ref[2 * L + 1] = x[1];
    }
    cen.push_back({c, l, image(f, x[0], ref[2 * L], 0), image(f, x[1], ref[2 * L + 1], 1)});
  }
  const size_t n = cen.size();
  const double gap = opt.centre_gap, gap2 = gap * gap;
  std::vector<size_t> order(n);
  for (size_t a = 0; a < n; ++a) order[a] = a;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return cen[a].group != cen[b].group ? cen[a].group < cen[b].group : cen[a].x != cen[b].x ? cen[a].x < cen[b].x : a < b;
  });
  std::vector<std::pair<size_t, size_t>> pairs;  // (lower index, higher index), closer than the gap
  for (size_t u = 0; u < n; ++u)
    for (size_t v = u + 1; v < n; ++v) {
      const Centre &A = cen[order[u]], &B = cen[order[v]];
      if (B.group != A.group || B.x - A.x >= gap) break;
      if ((B.x - A.x) * (B.x - A.x) + (B.y - A.y) * (B.y - A.y) < gap2)
        pairs.emplace_back(std::min(order[u], order[v]), std::max(order[u], order[v]));
    }
  std::sort(pairs.begin(), pairs.end());  // a fixed order, whatever the sort above did with ties
  std::vector<int> close(n, 1);           // centres within the gap, itself included
  for (const auto& [a, b] : pairs) {
    ++close[a];
    ++close[b];
  }
  constexpr size_t kNone = static_cast<size_t>(-1);
  const auto core = [&](size_t a) { return close[a] >= opt.min_cells; };
  UnionFind cores(static_cast<int>(n));        // only cores are united
  std::vector<size_t> lowest_core(n, kNone);  // of a non-core centre: the lowest core within the gap
  for (const auto& [a, b] : pairs) {
    if (core(a) && core(b))
      cores.unite(static_cast<int>(a), static_cast<int>(b));
    else if (core(a))
      lowest_core[b] = std::min(lowest_core[b], a);
    else if (core(b))
      lowest_core[a] = std::min(lowest_core[a], b);
  }
  std::vector<size_t> owner(n, kNone);  // a representative of each centre's candidate
  for (size_t a = 0; a < n; ++a) {
    const size_t c = core(a) ? a : lowest_core[a];
    if (c != kNone) owner[a] = static_cast<size_t>(cores.find(static_cast<int>(c)));
  }
  std::vector<int> members(n, 0), label_of(n, -1);
  for (size_t a = 0; a < n; ++a)
    if (owner[a] != kNone) ++members[owner[a]];
  Clusters sub;
  sub.label.assign(static_cast<size_t>(f.cells()), -1);
  cx.clear();
  cy.clear();
  for (size_t a = 0; a < n; ++a) {
    const size_t r = owner[a];
    if (r == kNone || members[r] < opt.min_cells) continue;
    if (label_of[r] < 0) {
      label_of[r] = sub.count++;
      sub.size.push_back(0);
      cx.push_back(0);
      cy.push_back(0);
    }
    const size_t L = static_cast<size_t>(label_of[r]);
    sub.label[static_cast<size_t>(cen[a].cell)] = label_of[r];
    ++sub.size[L];
    cx[L] += cen[a].x;
    cy[L] += cen[a].y;
  }
  for (size_t L = 0; L < cx.size(); ++L) {
    cx[L] /= sub.size[L];
    cy[L] /= sub.size[L];
  }
  return sub;
}

}  // namespace

Rotation find_rotating(const Frame& f, const Clusters& cl, const RotationOptions& opt) {
  const std::vector<double> order = milling_order(f, cl);
  Rotation r;
  int cells = 0;
  std::vector<char> split(order.size(), 0);
  bool any = false;
  for (size_t L = 0; L < order.size(); ++L) {
    if (cl.size[L] < opt.min_cells) continue;
    if (order[L] >= opt.min_order) {
      ++r.aggregates;
      cells += cl.size[L];
    } else if (opt.split) {
      split[L] = 1;
      any = true;
    }
  }
  if (any) {
    std::vector<double> cx, cy;
    const Clusters sub = split_by_centres(f, cl, split, opt, cx, cy);
    const Milling m = milling(f, sub);
    for (size_t L = 0; L < m.order.size(); ++L) {
      const double off = std::hypot(image(f, cx[L], m.x[L], 0) - m.x[L], image(f, cy[L], m.y[L], 1) - m.y[L]);
      if (m.order[L] < opt.min_order || off > opt.max_offset * m.radius[L]) continue;
      ++r.aggregates;
      ++r.split_aggregates;
      cells += sub.size[L];
    }
  }
  r.rotating_fraction = f.cells() > 0 ? static_cast<double>(cells) / f.cells() : 0.0;
  return r;
}

Rotation find_rotating(const Frame& f, const RotationOptions& opt) {
  return find_rotating(f, find_clusters(f, opt.contact), opt);
}

}  // namespace myxo::analysis
