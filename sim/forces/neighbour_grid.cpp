#include "myxo/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

void NeighbourGrid::build(const Population& pop, const Positions& r, double reach, double box,
                          const std::vector<int>* members) {
  const int N = pop.N, cells = pop.cells();
  spc_ = N - 1;
  const int nseg = cells * spc_;
  periodic_ = box > 0;
  box_ = periodic_ ? box : 0.0;
  half_box_ = 0.5 * box_;
  reach_ = reach;
  const bool three = r.cols() == 3;
  for (auto* v : {&mx_, &my_, &hl_, &len_}) v->resize(nseg);
  mz_.resize(three ? nseg : 0);
  bin_x_.resize(nseg);
  bin_y_.resize(nseg);
  span_.assign(nseg, 1);
  // Every segment, or only the members (ascending): the others are neither binned nor long.
  const auto each = [&](auto&& fn) {
    if (members) {
      for (const int s : *members) fn(s);
    } else {
      for (int s = 0; s < nseg; ++s) fn(s);
    }
  };

  // Midpoints (wrapped into the box when periodic), half lengths, the mean finite length.
  double sum = 0, longest = 0;
  int finite = 0;
  each([&](int s) {
    const int p = s + s / spc_;  // c * N + i for s = c * (N - 1) + i
    const double ax = r(p, 0), ay = r(p, 1), bx = r(p + 1, 0), by = r(p + 1, 1);
    const double ex = bx - ax, ey = by - ay;
    double l2 = ex * ex + ey * ey;
    if (three) {
      const double az = r(p, 2), bz = r(p + 1, 2), ez = bz - az;
      l2 += ez * ez;
      mz_[s] = 0.5 * (az + bz);
    }
    const double len = std::sqrt(l2);
    len_[s] = len;
    hl_[s] = 0.5 * len;
    if (std::isfinite(len)) {
      sum += len;
      longest = std::max(longest, len);
      ++finite;
    }
    double x = 0.5 * (ax + bx), y = 0.5 * (ay + by);
    if (periodic_) {
      x -= std::floor(x / box) * box;
      y -= std::floor(y / box) * box;
    }
    mx_[s] = x;
    my_[s] = y;
  });
  // Long: among the kLong longest (finite) segments, those longer than 1.5x the mean (D41).
  double limit = std::numeric_limits<double>::infinity();
  if (finite > kLong && longest > 1.5 * sum / finite) {
    std::vector<double>& f = scratch_;
    f.clear();
    each([&](int s) {
      if (std::isfinite(len_[s])) f.push_back(len_[s]);
    });
    std::nth_element(f.begin(), f.end() - kLong - 1, f.end());
    limit = std::max(1.5 * sum / finite, *(f.end() - kLong - 1));
  }
  long_.clear();
  double longest_short = 0;
  each([&](int s) {
    if (len_[s] > limit) long_.push_back(s);  // (a non-finite length is short: never near anything)
    else if (len_[s] > longest_short) longest_short = len_[s];
  });
  h_ = (longest_short + reach) * kMargin;

  double x0 = 0, y0 = 0;
  if (periodic_) {
    nx_ = ny_ = std::max(1, static_cast<int>(std::floor(box / h_)));
    if (nx_ < 3) nx_ = ny_ = 1;  // too small a box for a 3x3 stencil without repeats
    h_ = box / nx_;
  } else {
    double x1 = 0, y1 = 0;
    bool first = true;
    each([&](int s) {
      if (first) {
        x0 = x1 = mx_[s];
        y0 = y1 = my_[s];
        first = false;
      }
      x0 = std::min(x0, mx_[s]);
      x1 = std::max(x1, mx_[s]);
      y0 = std::min(y0, my_[s]);
      y1 = std::max(y1, my_[s]);
    });
    // Cap the bin count at a few per segment: scattered cells must not allocate a huge grid.
    const double cap = 4.0 * (members ? static_cast<int>(members->size()) : nseg) + 16;
    if (!std::isfinite(x1 - x0) || !std::isfinite(y1 - y0)) x0 = x1 = y0 = y1 = 0;  // non-finite: one bin
    while (((x1 - x0) / h_ + 1) * ((y1 - y0) / h_ + 1) > cap) h_ *= 2;
    nx_ = bin_index((x1 - x0) / h_, 1 << 30) + 1;
    ny_ = bin_index((y1 - y0) / h_, 1 << 30) + 1;
  }
  const int nb = nx_ * ny_;
  start_.assign(nb + 1, 0);
  std::vector<int>& bin_of = bin_of_;
  bin_of.assign(nseg, -1);
  each([&](int s) {
    const int bx = bin_index((mx_[s] - x0) / h_, nx_), by = bin_index((my_[s] - y0) / h_, ny_);
    bin_x_[s] = bx;
    bin_y_[s] = by;
    if (len_[s] > limit) {  // a long segment: the bins its half length + reach + a short half span
      const double k = std::ceil((hl_[s] + 0.5 * longest_short + reach) * kMargin / h_);
      span_[s] = static_cast<int>(std::min(k, static_cast<double>(std::max(nx_, ny_))));
      return;
    }
    bin_of[s] = by * nx_ + bx;
    ++start_[bin_of[s] + 1];
  });
  for (int b = 0; b < nb; ++b) start_[b + 1] += start_[b];
  const int nshort = start_[nb];
  sorted_.resize(nshort);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  each([&](int s) {
    if (bin_of[s] >= 0) sorted_[fill[bin_of[s]]++] = s;  // stable: ascending segment id per bin
  });
  slot_of_.assign(nseg, -1);
  for (int k = 0; k < nshort; ++k) slot_of_[sorted_[k]] = k;
  for (auto* v : {&mx_sorted_, &my_sorted_, &hl_sorted_}) v->resize(nshort);
  mz_sorted_.resize(three ? nshort : 0);
  for (int k = 0; k < nshort; ++k) {
    const int s = sorted_[k];
    mx_sorted_[k] = mx_[s];
    my_sorted_[k] = my_[s];
    hl_sorted_[k] = hl_[s];
    if (three) mz_sorted_[k] = mz_[s];
  }
}

}  // namespace myxo
