#include "myxo/init.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "myxo/neighbour_grid.hpp"
#include "myxo/segment.hpp"

namespace myxo::init {

namespace {

// Particles of a straight cell centred at c along axis a; k^e = +1 moves towards -a.
void place_straight(Population& pop, int cell, const Eigen::Vector2d& centre, const Eigen::Vector2d& axis,
                    double l0) {
  const int N = pop.N;
  for (int i = 0; i < N; ++i) pop.r.row(cell * N + i) = centre + (i - 0.5 * (N - 1)) * l0 * axis;
}

// Whether cell `c` comes closer than W to any of cells [0, c) (minimum image if box > 0).
// Simple and O(c*N^2) per call: used only for the few-cell placements.
bool touches_earlier(const Population& pop, int c, double W, double box) {
  const int N = pop.N;
  for (int o = 0; o < c; ++o)
    for (int i = 0; i + 1 < N; ++i)
      for (int j = 0; j + 1 < N; ++j) {
        const Eigen::Vector2d a1 = pop.r.row(c * N + i), b1 = pop.r.row(c * N + i + 1);
        const Eigen::Vector2d shift = periodic_shift(a1, pop.r.row(o * N + j).transpose(), box);
        const ClosestPoints cp = closest_points(a1, b1, pop.r.row(o * N + j).transpose() + shift,
                                                pop.r.row(o * N + j + 1).transpose() + shift);
        if (cp.dist2 < W * W) return true;
      }
  return false;
}

}  // namespace

Population straight(const CellParams& cell, double offset_fraction, double angle) {
  Population pop;
  pop.resize(1, cell.N);
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), n(-u.y(), u.x());
  for (int i = 0; i < cell.N; ++i) pop.r.row(i) = -i * cell.l0() * u;  // particle 0 leads (k^e = +1)
  pop.r.row(cell.N - 1) += offset_fraction * cell.W * n;
  return pop;
}

Population two_random(const CellParams& cell, double square, Rng& rng) {
  Population pop;
  pop.resize(2, cell.N);
  for (int c = 0; c < 2; ++c) {
    for (int attempt = 0;; ++attempt) {
      if (attempt > 10000) throw std::runtime_error("two-random: cannot place two cells without overlap");
      const Eigen::Vector2d lead(rng.uniform(0, square), rng.uniform(0, square));
      const double th = rng.uniform(0, 2 * M_PI);
      const Eigen::Vector2d u(std::cos(th), std::sin(th));
      for (int i = 0; i < cell.N; ++i) pop.r.row(c * cell.N + i) = lead - i * cell.l0() * u;
      pop.ke[c] = 1;
      if (!touches_earlier(pop, c, cell.W, 0)) break;
    }
  }
  return pop;
}

Population random(const CellParams& cell, int cells, double box, bool aligned, Rng& rng, bool periodic) {
  const double image = periodic ? box : 0.0;  // box used for minimum images
  const double lo = periodic ? 0.0 : -0.5 * box;
  Population pop;
  pop.resize(cells, cell.N);
  const int N = cell.N, spc = N - 1;
  // Random sequential addition: a candidate cell is tested against the cells already placed,
  // through a grid of their segment midpoints (bins of one segment length plus W).
  const double h = cell.l0() + cell.W;
  int nb = static_cast<int>(std::floor(box / h));
  if (nb < 3) nb = 1;  // a 3x3 stencil would visit bins twice: one bin holds everything
  const double hb = box / nb;
  std::vector<std::vector<int>> bins(static_cast<size_t>(nb) * nb);
  auto bin_of = [&](const Eigen::Vector2d& m, int& bx, int& by) {
    bx = static_cast<int>(std::floor((m.x() - std::floor(m.x() / box) * box) / hb)) % nb;
    by = static_cast<int>(std::floor((m.y() - std::floor(m.y() / box) * box) / hb)) % nb;
  };
  for (int c = 0; c < cells; ++c) {
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      const Eigen::Vector2d centre(rng.uniform(lo, lo + box), rng.uniform(lo, lo + box));
      const double th = aligned ? 0.0 : rng.uniform(0, 2 * M_PI);
      place_straight(pop, c, centre, Eigen::Vector2d(std::cos(th), std::sin(th)), cell.l0());
      bool ok = true;
      for (int i = 0; i < spc && ok; ++i) {
        const Eigen::Vector2d a1 = pop.r.row(c * N + i), b1 = pop.r.row(c * N + i + 1);
        int bx, by;
        bin_of(0.5 * (a1 + b1), bx, by);
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            const auto& bin = bins[((by + dy + nb) % nb) * nb + (bx + dx + nb) % nb];
            for (int q : bin) {
              const int p = (q / spc) * N + q % spc;
              const Eigen::Vector2d shift = periodic_shift(a1, pop.r.row(p).transpose(), image);
              const ClosestPoints cp = closest_points(a1, b1, pop.r.row(p).transpose() + shift,
                                                      pop.r.row(p + 1).transpose() + shift);
              if (cp.dist2 < cell.W * cell.W) {
                ok = false;
                break;
              }
            }
            if (nb == 1) dx = dy = 2;  // the single bin was the whole box
          }
      }
      if (!ok) continue;
      placed = true;
      pop.ke[c] = rng.uniform() < 0.5 ? 1 : -1;
      for (int i = 0; i < spc; ++i) {
        int bx, by;
        bin_of(0.5 * (pop.r.row(c * N + i) + pop.r.row(c * N + i + 1)).transpose(), bx, by);
        bins[by * nb + bx].push_back(c * spc + i);
      }
    }
    if (!placed)
      throw std::runtime_error("cannot place " + std::to_string(cells) + " cells without overlap in a " +
                               std::to_string(box * 1e6) + " um box (placed " + std::to_string(c) +
                               "); lower the density or use init.kind = \"aligned-packed\"");
  }
  wrap_cells_into_box(pop, image);
  return pop;
}

Population aligned_packed(const CellParams& cell, int cells, double box, Rng& rng) {
  // Rows along x, spaced >= W apart; cells in a row spaced >= L apart (end caps just touch).
  const int per_row = static_cast<int>(std::floor(box / cell.L * (1 + 1e-9)));
  const int rows = per_row > 0 ? (cells + per_row - 1) / per_row : 0;
  if (per_row < 1 || box / rows < cell.W * (1 - 1e-9))
    throw std::runtime_error("aligned-packed: " + std::to_string(cells) + " cells do not fit in a " +
                             std::to_string(box * 1e6) + " um box without overlap");
  Population pop;
  pop.resize(cells, cell.N);
  const double dy = box / rows, dx = box / per_row;
  int c = 0;
  for (int row = 0; row < rows && c < cells; ++row) {
    const double shift = rng.uniform(0, dx);  // the small random perturbation of Fig 2.A.7: moves no cell into another
    for (int k = 0; k < per_row && c < cells; ++k, ++c) {
      place_straight(pop, c, Eigen::Vector2d(shift + (k + 0.5) * dx, (row + 0.5) * dy), Eigen::Vector2d(1, 0),
                     cell.l0());
      pop.ke[c] = rng.uniform() < 0.5 ? 1 : -1;
    }
  }
  wrap_cells_into_box(pop, box);
  return pop;
}

Population from_positions(int N, const std::vector<double>& xy, const std::vector<int>& direction) {
  if (N < 2 || xy.size() % (2 * static_cast<size_t>(N)) != 0)
    throw std::runtime_error("initial positions: expected cells x N x 2 coordinates");
  const int cells = static_cast<int>(xy.size() / (2 * N));
  if (static_cast<int>(direction.size()) != cells)
    throw std::runtime_error("initial positions: one engine direction per cell expected");
  Population pop;
  pop.resize(cells, N);
  for (int p = 0; p < cells * N; ++p) pop.r.row(p) = Eigen::Vector2d(xy[2 * p], xy[2 * p + 1]);
  for (int c = 0; c < cells; ++c) {
    if (direction[c] != 1 && direction[c] != -1)
      throw std::runtime_error("initial positions: engine direction must be +1 or -1");
    pop.ke[c] = direction[c];
  }
  return pop;
}

Population from_frame(const Frame& f) {
  if (f.dims == 2) {
    std::vector<int> dir(f.direction.begin(), f.direction.end());
    return from_positions(f.N, f.position, dir);
  }
  if (f.dims != 3) throw std::runtime_error("initial frame: dims must be 2 or 3, got " + std::to_string(f.dims));
  if (f.N < 2 || f.position.size() % (3 * static_cast<size_t>(f.N)) != 0)
    throw std::runtime_error("initial frame: expected cells x N x 3 coordinates");
  const int cells = f.cells();
  if (static_cast<int>(f.direction.size()) != cells)
    throw std::runtime_error("initial frame: one engine direction per cell expected");
  Population pop;
  pop.resize(cells, f.N, 3);
  std::copy(f.position.begin(), f.position.end(), pop.r.data());
  for (int c = 0; c < cells; ++c) {
    if (f.direction[c] != 1 && f.direction[c] != -1)
      throw std::runtime_error("initial frame: engine direction must be +1 or -1");
    pop.ke[c] = f.direction[c];
  }
  return pop;
}

namespace {
template <int D>
double min_separation_d(const Population& pop, double box) {
  using V = VecD<D>;
  NeighbourGrid grid;
  double reach = 0;
  for (int p = 0; p + 1 < pop.particles(); ++p) reach = std::max(reach, (pop.r.row(p + 1) - pop.r.row(p)).norm());
  grid.build(pop, pop.r, std::max(reach, 1e-9), box);
  const int N = pop.N, spc = N - 1;
  double best = std::numeric_limits<double>::infinity();
  for (int s = 0; s < pop.cells() * spc; ++s) {
    const int cs = s / spc, i = s % spc, ps = cs * N + i;
    grid.for_each_near(s, [&](int q) {
      const int cq = q / spc, j = q % spc;
      if (q <= s || (cq == cs && std::abs(i - j) < 2)) return;
      const int pq = cq * N + j;
      const V a1 = at<D>(pop.r, ps), b1 = at<D>(pop.r, ps + 1);
      const V shift = periodic_shift<D>(a1, at<D>(pop.r, pq), box);
      const V a2 = at<D>(pop.r, pq) + shift, b2 = at<D>(pop.r, pq + 1) + shift;
      const ClosestPointsD<D> cp = closest_points<D>(a1, b1, a2, b2);
      best = std::min(best, std::sqrt(cp.dist2));
    });
  }
  return best;
}
}  // namespace

double min_separation(const Population& pop, double box) {
  return with_dim(pop.r.cols(), [&](auto D) { return min_separation_d<D.value>(pop, box); });
}

}  // namespace myxo::init
