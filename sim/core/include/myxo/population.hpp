#pragma once
// Population state: contiguous arrays, one particle per row.
// Particle i of cell c is row c*N + i. Positions are continuous within a cell
// (a cell is never cut by the periodic wrap); whole cells are shifted by box
// multiples so that each cell's first particle lies inside the box.
#include <Eigen/Core>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace myxo {

// One particle per row; cols() is the dimension D, 2 (x, y) or 3 (x, y, z; Chapter 6).
using Positions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <int D>
using VecD = Eigen::Matrix<double, D, 1>;

// Row `row` of r (r.cols() == D) as a fixed-size vector, without a copy: what the force kernels,
// templates on D, read and write.
template <int D>
inline Eigen::Map<const VecD<D>> at(const Positions& r, Eigen::Index row) {
  return Eigen::Map<const VecD<D>>(r.data() + row * D);
}
template <int D>
inline Eigen::Map<VecD<D>> at(Positions& r, Eigen::Index row) {
  return Eigen::Map<VecD<D>>(r.data() + row * D);
}

// Calls fn(std::integral_constant<int, D>{}) with D = dim (3), else D = 2: the one dispatch of
// a kernel templated on the dimension.
template <class Fn>
inline decltype(auto) with_dim(Eigen::Index dim, Fn&& fn) {
  if (dim == 3) return fn(std::integral_constant<int, 3>{});
  return fn(std::integral_constant<int, 2>{});
}

struct Population {
  int N = 10;                        // particles per cell
  Positions r;                       // (cells*N) x D, m
  std::vector<int> ke;               // engine direction per cell: +1 (particle 0 leads) or -1
  std::vector<double> t_last_reversal;  // s
  std::vector<double> T_R;              // current reversal interval per cell, s (inf: never)
  std::vector<uint8_t> restricted;      // per particle: lateral restriction on (Chapter 3); empty: none

  int dim() const { return static_cast<int>(r.cols()); }  // D: 2, or 3 (Chapter 6)
  int cells() const { return static_cast<int>(ke.size()); }
  int particles() const { return static_cast<int>(r.rows()); }
  int row(int cell, int i) const { return cell * N + i; }
  // First particle row of segment s (segment i of cell c is s = c (N - 1) + i; its row is c N + i).
  int segment_row(int s) const { return s + s / (N - 1); }
  // Index of the leading / trailing particle within a cell.
  int lead(int cell) const { return ke[cell] > 0 ? 0 : N - 1; }
  int trail(int cell) const { return ke[cell] > 0 ? N - 1 : 0; }

  void resize(int cells, int n, int d = 2) {
    N = n;
    r.setZero(static_cast<Eigen::Index>(cells) * n, d);
    ke.assign(cells, 1);
    t_last_reversal.assign(cells, 0.0);
    T_R.assign(cells, 0.0);
  }
};

}  // namespace myxo

#include <cmath>

namespace myxo {

// Shifts each whole cell by box multiples so that its first particle lies in
// [0, box)^2 (x and y only: z, in 3D, is never periodic). A cell is never cut: its shape is
// unchanged. box <= 0: no-op.
inline void wrap_cells_into_box(Population& pop, double box) {
  if (box <= 0) return;
  for (int c = 0; c < pop.cells(); ++c) {
    const int p0 = c * pop.N;
    const double sx = std::floor(pop.r(p0, 0) / box) * box, sy = std::floor(pop.r(p0, 1) / box) * box;
    if (sx == 0 && sy == 0) continue;
    for (int i = 0; i < pop.N; ++i) {
      pop.r(p0 + i, 0) -= sx;
      pop.r(p0 + i, 1) -= sy;
    }
  }
}

}  // namespace myxo
