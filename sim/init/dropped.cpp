// Initial configurations of the 3D model (thesis 6.2, 6.3; docs/MODEL.md D68): a 2D
// configuration laid on the substratum, and cells "dropped": placed above the substratum with
// random 3D orientations, to be pushed down by the pseudo surface tension.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/init.hpp"
#include "myxo/segment.hpp"

namespace myxo::init {

Population on_substratum(const Population& flat, double W, double roughness, Rng* rng) {
  if (flat.dim() == 3) return flat;
  Population p = flat;
  p.r.resize(flat.r.rows(), 3);
  for (Eigen::Index i = 0; i < flat.r.rows(); ++i) {
    p.r(i, 0) = flat.r(i, 0);
    p.r(i, 1) = flat.r(i, 1);
    p.r(i, 2) = 0.5 * W;  // touching the plane z = 0 (thesis 6.2: the reaction acts below W/2)
    if (roughness > 0 && rng) p.r(i, 2) += rng->uniform(0, roughness);
  }
  return p;
}

double dropped_height(const CellParams& cell, int cells, double box) {
  const double volume = cells / kDroppedDensity;  // m^3 of slab for the cells
  return 0.5 * cell.W + std::max(cell.L, volume / (box * box));
}

Population dropped(const CellParams& cell, int cells, double box, double height, Rng& rng) {
  const int N = cell.N, spc = N - 1;
  const double l0 = cell.l0(), span = (N - 1) * l0, lo = 0.5 * cell.W;
  if (!(height - lo >= span))
    throw std::runtime_error("dropped: init.height " + std::to_string(height * 1e6) + " um leaves no room for a cell (" +
                             std::to_string((lo + span) * 1e6) + " um needed)");
  Population pop;
  pop.resize(cells, N, 3);
  // Random sequential addition through 3D bins of segment midpoints (x, y periodic; z not).
  // Bins at least h = l0 + W wide (the +-1 bin search then sees every overlap), coarsened so that
  // there are at most ~4 per segment (a tall slab or a wide sparse box would otherwise allocate
  // gigabytes of empty bins); coarser bins change only the work, never which cells are placed.
  const double h = l0 + cell.W;
  const double max_bins = std::min(16777216.0, std::max(64.0, 4.0 * cells * spc));
  const int nz = static_cast<int>(std::min(std::ceil(height / h), std::max(1.0, std::floor(max_bins / 9)))) + 1;
  const double hz = std::max(h, height / (nz - 1));
  int nb = static_cast<int>(std::min(std::floor(box / h), std::floor(std::sqrt(max_bins / nz))));
  if (nb < 3) nb = 1;
  const double hb = box / nb;
  std::vector<std::vector<int>> bins(static_cast<size_t>(nb) * nb * nz);
  auto bin = [&](const Eigen::Vector3d& m, int& bx, int& by, int& bz) {
    bx = static_cast<int>(std::floor((m.x() - std::floor(m.x() / box) * box) / hb)) % nb;
    by = static_cast<int>(std::floor((m.y() - std::floor(m.y() / box) * box) / hb)) % nb;
    bz = std::clamp(static_cast<int>(std::floor(m.z() / hz)), 0, nz - 1);
  };
  for (int c = 0; c < cells; ++c) {
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      const double uz = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * M_PI), s = std::sqrt(1 - uz * uz);
      const Eigen::Vector3d u(s * std::cos(phi), s * std::sin(phi), uz);  // uniform on the sphere
      const double reach = 0.5 * span * std::abs(uz);
      const Eigen::Vector3d centre(rng.uniform(0, box), rng.uniform(0, box), rng.uniform(lo + reach, height - reach));
      for (int i = 0; i < N; ++i) pop.r.row(c * N + i) = (centre + (i - 0.5 * (N - 1)) * l0 * u).transpose();
      bool ok = true;
      for (int i = 0; i < spc && ok; ++i) {
        const Eigen::Vector3d a1 = at<3>(pop.r, c * N + i), b1 = at<3>(pop.r, c * N + i + 1);
        int bx, by, bz;
        bin(0.5 * (a1 + b1), bx, by, bz);
        for (int dz = -1; dz <= 1 && ok; ++dz) {
          if (bz + dz < 0 || bz + dz >= nz) continue;
          for (int dy = (nb == 1 ? 0 : -1); dy <= (nb == 1 ? 0 : 1) && ok; ++dy)
            for (int dx = (nb == 1 ? 0 : -1); dx <= (nb == 1 ? 0 : 1) && ok; ++dx) {
              const auto& b = bins[(static_cast<size_t>(bz + dz) * nb + (by + dy + nb) % nb) * nb + (bx + dx + nb) % nb];
              for (int q : b) {
                const int p = (q / spc) * N + q % spc;
                const Eigen::Vector3d shift = periodic_shift<3>(a1, at<3>(pop.r, p), box);
                const ClosestPointsD<3> cp = closest_points<3>(a1, b1, at<3>(pop.r, p) + shift, at<3>(pop.r, p + 1) + shift);
                if (cp.dist2 < cell.W * cell.W) {
                  ok = false;
                  break;
                }
              }
            }
        }
      }
      if (!ok) continue;
      placed = true;
      pop.ke[c] = rng.uniform() < 0.5 ? 1 : -1;
      for (int i = 0; i < spc; ++i) {
        int bx, by, bz;
        bin(0.5 * (at<3>(pop.r, c * N + i) + at<3>(pop.r, c * N + i + 1)), bx, by, bz);
        bins[(static_cast<size_t>(bz) * nb + by) * nb + bx].push_back(c * spc + i);
      }
    }
    if (!placed)
      throw std::runtime_error("dropped: cannot place " + std::to_string(cells) + " cells without overlap below " +
                               std::to_string(height * 1e6) + " um (placed " + std::to_string(c) +
                               "); raise init.height");
  }
  wrap_cells_into_box(pop, box);
  return pop;
}

}  // namespace myxo::init
