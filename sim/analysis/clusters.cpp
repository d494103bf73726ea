// Clusters of thesis 4.2 "cell clustering": neighbour cells are close (segment centre lines
// closer than W + W/4, periodic minimum image) and oriented alike (polar angle <= pi/6);
// clusters are the connected components of >= 2 cells. Uniform grid of segment midpoints.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "myxo/analysis.hpp"
#include "union_find.hpp"

namespace myxo::analysis {

namespace {

double cross(const double o[2], const double a[2], const double b[2]) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// Squared distance from point p to segment [a, b].
double point_segment2(const double p[2], const double a[2], const double b[2]) {
  const double ux = b[0] - a[0], uy = b[1] - a[1];
  const double wx = p[0] - a[0], wy = p[1] - a[1];
  const double uu = ux * ux + uy * uy;
  double t = uu > 0 ? (wx * ux + wy * uy) / uu : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = wx - t * ux, ey = wy - t * uy;
  return ex * ex + ey * ey;
}

// Squared minimum distance between 2D segments: 0 for a proper crossing, else the minimum is
// attained at an endpoint of one of them.
double segment_distance2(const double p0[2], const double p1[2], const double q0[2], const double q1[2]) {
  const double d1 = cross(q0, q1, p0), d2 = cross(q0, q1, p1);
  const double d3 = cross(p0, p1, q0), d4 = cross(p0, p1, q1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0.0;
  return std::min(std::min(point_segment2(p0, q0, q1), point_segment2(p1, q0, q1)),
                  std::min(point_segment2(q0, p0, p1), point_segment2(q1, p0, p1)));
}

// Geometry shared by the grid and brute-force versions.
struct Prepared {
  int M = 0, S = 0;            // cells, segments per cell
  double cutoff = 0;           // centre-line distance below which segments touch
  double cutoff2 = 0;          // its square
  double cos_max = 1;
  bool periodic = false;
  double box[2] = {0, 0};
  std::vector<double> o;       // per cell: unit orientation (x, y)
  std::vector<double> seg;     // per segment (cell-major): x0 y0 x1 y1
};

Prepared prepare(const Frame& f, const ClusterOptions& opt) {
  if (f.dims != 2 && f.dims != 3) throw std::invalid_argument("find_clusters: frames must be 2D or 3D");
  Prepared p;
  p.M = f.cells();
  p.S = f.N > 1 ? f.N - 1 : 1;
  const double sep = opt.separation < 0 ? f.width / 4 : opt.separation;
  p.cutoff = f.width + sep;
  p.cutoff2 = p.cutoff * p.cutoff;
  p.cos_max = std::cos(opt.max_angle);
  p.periodic = f.periodic && f.box[0] > 0 && f.box[1] > 0;
  p.box[0] = f.box[0];
  p.box[1] = f.box[1];
  p.o.resize(static_cast<size_t>(p.M) * 2);
  p.seg.resize(static_cast<size_t>(p.M) * p.S * 4);
  for (int c = 0; c < p.M; ++c) {
    orientation(f, c, opt.orientation, p.o[2 * static_cast<size_t>(c)], p.o[2 * static_cast<size_t>(c) + 1]);
    const int d = f.dims;  // 3D: the segments' projections on the substrate plane (x, y)
    const double* r = f.position.data() + static_cast<size_t>(c) * f.N * d;
    for (int s = 0; s < p.S; ++s) {
      double* q = p.seg.data() + (static_cast<size_t>(c) * p.S + s) * 4;
      const int i1 = f.N > 1 ? s + 1 : 0;
      q[0] = r[d * s];
      q[1] = r[d * s + 1];
      q[2] = r[d * i1];
      q[3] = r[d * i1 + 1];
    }
  }
  return p;
}

bool aligned(const Prepared& p, int a, int b) {
  const double d = p.o[2 * static_cast<size_t>(a)] * p.o[2 * static_cast<size_t>(b)] +
                   p.o[2 * static_cast<size_t>(a) + 1] * p.o[2 * static_cast<size_t>(b) + 1];
  return d >= p.cos_max - 1e-12;
}

// Squared distance between segments i and j (global indices), periodic minimum image of the
// midpoints.
double seg_dist2(const Prepared& p, size_t i, size_t j) {
  const double* a = p.seg.data() + i * 4;
  const double* b = p.seg.data() + j * 4;
  double sx = 0, sy = 0;
  if (p.periodic) {
    const double dx = 0.5 * (b[0] + b[2] - a[0] - a[2]);
    const double dy = 0.5 * (b[1] + b[3] - a[1] - a[3]);
    sx = -p.box[0] * std::round(dx / p.box[0]);
    sy = -p.box[1] * std::round(dy / p.box[1]);
  }
  const double q0[2] = {b[0] + sx, b[1] + sy}, q1[2] = {b[2] + sx, b[3] + sy};
  return segment_distance2(a, a + 2, q0, q1);
}

bool cells_touch(const Prepared& p, int a, int b) {
  for (int s = 0; s < p.S; ++s)
    for (int t = 0; t < p.S; ++t)
      if (seg_dist2(p, static_cast<size_t>(a) * p.S + s, static_cast<size_t>(b) * p.S + t) < p.cutoff2) return true;
  return false;
}

Clusters label(UnionFind& uf, int M) {
  Clusters out;
  out.label.assign(static_cast<size_t>(M), -1);
  std::vector<int32_t> root_label(static_cast<size_t>(M), -1);
  int clustered = 0;
  for (int c = 0; c < M; ++c) {
    const int r = uf.find(c);
    const int sz = uf.size[static_cast<size_t>(r)];
    out.max_size = std::max(out.max_size, sz);
    if (sz < 2) continue;
    ++clustered;
    if (root_label[static_cast<size_t>(r)] < 0) {
      root_label[static_cast<size_t>(r)] = out.count++;
      out.size.push_back(sz);
    }
    out.label[static_cast<size_t>(c)] = root_label[static_cast<size_t>(r)];
  }
  out.clustered_fraction = M > 0 ? static_cast<double>(clustered) / M : 0.0;
  return out;
}

}  // namespace

double segment_distance(const double p0[2], const double p1[2], const double q0[2], const double q1[2]) {
  return std::sqrt(segment_distance2(p0, p1, q0, q1));
}

Clusters find_clusters_brute_force(const Frame& f, const ClusterOptions& opt) {
  const Prepared p = prepare(f, opt);
  UnionFind uf(p.M);
  for (int a = 0; a < p.M; ++a)
    for (int b = a + 1; b < p.M; ++b)
      if (aligned(p, a, b) && cells_touch(p, a, b)) uf.unite(a, b);
  return label(uf, p.M);
}

Clusters find_clusters(const Frame& f, const ClusterOptions& opt) {
  const Prepared p = prepare(f, opt);
  const size_t nseg = static_cast<size_t>(p.M) * p.S;
  if (p.M == 0) {
    UnionFind none(0);
    return label(none, 0);
  }
  // Midpoints and the largest half length: two segments within `cutoff` have midpoints closer
  // than cutoff + h_i + h_j <= cutoff + 2 h_max = cell side g.
  std::vector<double> mid(nseg * 2);
  double hmax = 0, lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (size_t i = 0; i < nseg; ++i) {
    const double* q = p.seg.data() + i * 4;
    double mx = 0.5 * (q[0] + q[2]), my = 0.5 * (q[1] + q[3]);
    hmax = std::max(hmax, 0.5 * std::hypot(q[2] - q[0], q[3] - q[1]));
    if (p.periodic) {
      mx -= p.box[0] * std::floor(mx / p.box[0]);
      my -= p.box[1] * std::floor(my / p.box[1]);
    }
    mid[2 * i] = mx;
    mid[2 * i + 1] = my;
    lo[0] = std::min(lo[0], mx);
    lo[1] = std::min(lo[1], my);
    hi[0] = std::max(hi[0], mx);
    hi[1] = std::max(hi[1], my);
  }
  double g = p.cutoff + 2 * hmax;
  if (!(g > 0)) g = 1e-9;
  int n[2];
  double origin[2], side[2];
  for (int k = 0; k < 2; ++k) {
    if (p.periodic) {
      origin[k] = 0;
      n[k] = std::max(1, static_cast<int>(std::floor(p.box[k] / g)));
      side[k] = p.box[k] / n[k];
    } else {
      origin[k] = lo[k];
      side[k] = g;
      const double extent = hi[k] - lo[k];
      // Cap the bin count for sparse, spread-out open-domain frames (4 bins per segment).
      const double cap = std::sqrt(4.0 * static_cast<double>(nseg)) + 1;
      if (extent / side[k] > cap) side[k] = extent / cap;
      n[k] = std::max(1, static_cast<int>(std::floor(extent / side[k])) + 1);
    }
  }
  auto bin_of = [&](size_t i, int k) {
    int b = static_cast<int>(std::floor((mid[2 * i + static_cast<size_t>(k)] - origin[k]) / side[k]));
    return std::clamp(b, 0, n[k] - 1);
  };
  // Counting sort of segments into bins.
  const size_t nbins = static_cast<size_t>(n[0]) * n[1];
  std::vector<int> start(nbins + 1, 0), order(nseg);
  std::vector<int> bin(nseg);
  for (size_t i = 0; i < nseg; ++i) {
    bin[i] = bin_of(i, 0) + n[0] * bin_of(i, 1);
    ++start[static_cast<size_t>(bin[i]) + 1];
  }
  for (size_t b = 0; b < nbins; ++b) start[b + 1] += start[b];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < nseg; ++i) order[static_cast<size_t>(fill[static_cast<size_t>(bin[i])]++)] = static_cast<int>(i);
  }
  UnionFind uf(p.M);
  std::vector<int> stencil;
  for (int by = 0; by < n[1]; ++by) {
    for (int bx = 0; bx < n[0]; ++bx) {
      stencil.clear();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          int x = bx + dx, y = by + dy;
          if (p.periodic) {
            x = (x % n[0] + n[0]) % n[0];
            y = (y % n[1] + n[1]) % n[1];
          } else if (x < 0 || y < 0 || x >= n[0] || y >= n[1]) {
            continue;
          }
          stencil.push_back(x + n[0] * y);
        }
      }
      std::sort(stencil.begin(), stencil.end());
      stencil.erase(std::unique(stencil.begin(), stencil.end()), stencil.end());
      const int self = bx + n[0] * by;
      for (int ii = start[static_cast<size_t>(self)]; ii < start[static_cast<size_t>(self) + 1]; ++ii) {
        const int i = order[static_cast<size_t>(ii)];
        const int ci = i / p.S;
        for (int nb : stencil) {
          for (int jj = start[static_cast<size_t>(nb)]; jj < start[static_cast<size_t>(nb) + 1]; ++jj) {
            const int j = order[static_cast<size_t>(jj)];
            const int cj = j / p.S;
            if (cj <= ci) continue;  // each unordered cell pair once per segment pair; no self
            if (uf.find(ci) == uf.find(cj) || !aligned(p, ci, cj)) continue;
            if (seg_dist2(p, static_cast<size_t>(i), static_cast<size_t>(j)) < p.cutoff2) uf.unite(ci, cj);
          }
        }
      }
    }
  }
  return label(uf, p.M);
}

}  // namespace myxo::analysis
