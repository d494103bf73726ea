#include "myxo/cell_stiffness.hpp"

namespace myxo {

void CellStiffness::add_rank1(int a, int b, double coeff, const double* n) {
  double mn[3];
  drag_.velocity_of(axes_, a, n, mn, restricted_);  // M_a n: the column space of M_a n n^T
  const int nb = D_ * N_, c = a / N_;
  const Eigen::Index col0 = static_cast<Eigen::Index>(c) * nb + static_cast<Eigen::Index>(b % N_) * D_;
  const int row0 = (a % N_) * D_;
  for (int y = 0; y < D_; ++y)
    for (int x = 0; x < D_; ++x) J_(row0 + x, col0 + y) += coeff * mn[x] * n[y];
}

void CellStiffness::add_pair(int px, double wx, int py, double wy, double k, const double* n) {
  const double w[2] = {1 - wx, wx}, v[2] = {1 - wy, wy};
  const bool same_cell = px / N_ == py / N_;
  const double self = same_cell ? -k : -2 * k;  // exact within a cell; the bound between cells
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) add_rank1(px + a, px + b, self * w[a] * w[b], n);
  if (same_cell) {  // the other segment's particles are in this block too
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) add_rank1(px + a, py + b, k * w[a] * v[b], n);
    return;
  }
  if (!couplings_) return;
  PairCoupling pc{px, py, wx, wy, k, {0, 0, 0}, {{0, 0, 0}, {0, 0, 0}}};
  for (int x = 0; x < D_; ++x) pc.n[x] = n[x];
  for (int a = 0; a < 2; ++a) drag_.velocity_of(axes_, px + a, n, pc.mn[a], restricted_);
  couplings_->push_back(pc);
}

}  // namespace myxo
