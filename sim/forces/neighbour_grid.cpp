#include "myxo/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

namespace myxo {

namespace {
// Bin of coordinate offset v (in bins) clamped to [0, n): a non-finite position (a run about to
// stop) lands in bin 0 instead of an undefined float-to-int conversion.
int bin_index(double v, int n) {
  if (!(v >= 0)) return 0;
  if (v >= n - 1) return n - 1;
  return static_cast<int>(v);
}
}  // namespace

void NeighbourGrid::build(const Population& pop, const Positions& r, double reach, double box) {
  const int N = pop.N, cells = pop.cells();
  spc_ = N - 1;
  const int nseg = cells * spc_;
  periodic_ = box > 0;
  bin_x_.resize(nseg);
  bin_y_.resize(nseg);
  bin_of_.resize(nseg);

  // Midpoints (wrapped into the box when periodic) and the longest segment.
  box_ = periodic_ ? box : 0.0;
  half_box_ = 0.5 * box_;
  mx_.resize(nseg);
  my_.resize(nseg);
  std::vector<double>& mx = mx_;
  std::vector<double>& my = my_;
  const bool three = r.cols() == 3;
  mz_.resize(three ? nseg : 0);
  double longest = 0;
  for (int c = 0; c < cells; ++c) {
    for (int i = 0; i < spc_; ++i) {
      const int p = c * N + i, s = c * spc_ + i;
      const double ax = r(p, 0), ay = r(p, 1), bx = r(p + 1, 0), by = r(p + 1, 1);
      const double ex = bx - ax, ey = by - ay;
      if (three) {
        const double az = r(p, 2), bz = r(p + 1, 2), ez = bz - az;
        longest = std::max(longest, ex * ex + ey * ey + ez * ez);
        mz_[s] = 0.5 * (az + bz);
      } else {
        longest = std::max(longest, ex * ex + ey * ey);
      }
      double x = 0.5 * (ax + bx), y = 0.5 * (ay + by);
      if (periodic_) {
        x -= std::floor(x / box) * box;
        y -= std::floor(y / box) * box;
      }
      mx[s] = x;
      my[s] = y;
    }
  }
  h_ = reach_ = std::sqrt(longest) + reach;
  double x0 = 0, y0 = 0;
  if (periodic_) {
    nx_ = ny_ = std::max(1, static_cast<int>(std::floor(box / h_)));
    if (nx_ < 3) nx_ = ny_ = 1;  // too small a box for a 3x3 stencil without repeats
    h_ = box / nx_;
  } else {
    double x1 = 0, y1 = 0;
    if (nseg > 0) {
      x0 = *std::min_element(mx.begin(), mx.end());
      x1 = *std::max_element(mx.begin(), mx.end());
      y0 = *std::min_element(my.begin(), my.end());
      y1 = *std::max_element(my.begin(), my.end());
    }
    // Cap the bin count at a few per segment: scattered cells must not allocate a huge grid.
    const double cap = 4.0 * nseg + 16;
    if (!std::isfinite(x1 - x0) || !std::isfinite(y1 - y0)) x0 = x1 = y0 = y1 = 0;  // non-finite: one bin
    while (((x1 - x0) / h_ + 1) * ((y1 - y0) / h_ + 1) > cap) h_ *= 2;
    nx_ = bin_index((x1 - x0) / h_, 1 << 30) + 1;
    ny_ = bin_index((y1 - y0) / h_, 1 << 30) + 1;
  }
  const int nb = nx_ * ny_;
  start_.assign(nb + 1, 0);
  for (int s = 0; s < nseg; ++s) {
    const int bx = bin_index((mx[s] - x0) / h_, nx_), by = bin_index((my[s] - y0) / h_, ny_);
    bin_x_[s] = bx;
    bin_y_[s] = by;
    bin_of_[s] = by * nx_ + bx;
    ++start_[bin_of_[s] + 1];
  }
  for (int b = 0; b < nb; ++b) start_[b + 1] += start_[b];
  sorted_.resize(nseg);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int s = 0; s < nseg; ++s) sorted_[fill[bin_of_[s]]++] = s;  // stable: ascending segment id per bin
  mx_sorted_.resize(nseg);
  my_sorted_.resize(nseg);
  for (int k = 0; k < nseg; ++k) {
    mx_sorted_[k] = mx[sorted_[k]];
    my_sorted_[k] = my[sorted_[k]];
  }
  mz_sorted_.resize(three ? nseg : 0);
  if (three)
    for (int k = 0; k < nseg; ++k) mz_sorted_[k] = mz_[sorted_[k]];
}

}  // namespace myxo
