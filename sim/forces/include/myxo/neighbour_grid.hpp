#pragma once
// Broad phase: a uniform cell grid over segment midpoints, with periodic wrap
// in a periodic box. Two segments closer than `reach` have midpoints closer
// than (longest segment + reach) = the bin size, so the 3x3 bins around a
// segment hold every candidate. Building is O(segments); never all pairs.
#include <vector>

#include "myxo/population.hpp"

namespace myxo {

class NeighbourGrid {
 public:
  // box > 0: periodic square of that side; box <= 0: open plane. r has 2 or 3 columns; the bins
  // are in x, y (in 3D: the substrate plane).
  void build(const Population& pop, const Positions& r, double reach, double box);

  // Calls fn(q) for every segment q in the 3x3 bins around segment s (s included).
  template <class Fn>
  void for_each_near(int s, Fn&& fn) const {
    for_each_slot(s, [&](int k) { fn(sorted_[k]); });
  }

  // Like for_each_near, but only for segments whose midpoint lies within the
  // reach (longest segment + reach, minimum image): the cheap pre-filter of the
  // narrow phase, reading only the grid's own contiguous arrays. D = 3: the distance includes
  // dz (the bins are in x, y only; z is never periodic). D must be the dimension built with.
  template <int D = 2, class Fn>
  void for_each_candidate(int s, Fn&& fn) const {
    const double x = mx_[s], y = my_[s], r2 = reach_ * reach_;
    [[maybe_unused]] double z = 0;
    if constexpr (D == 3) z = mz_[s];
    for_each_slot(s, [&](int k) {
      double dx = mx_sorted_[k] - x, dy = my_sorted_[k] - y;
      if (periodic_) {
        if (dx > half_box_) dx -= box_; else if (dx < -half_box_) dx += box_;
        if (dy > half_box_) dy -= box_; else if (dy < -half_box_) dy += box_;
      }
      if constexpr (D == 2) {
        if (dx * dx + dy * dy < r2) fn(sorted_[k]);
      } else {
        const double dz = mz_sorted_[k] - z;
        if (dx * dx + dy * dy + dz * dz < r2) fn(sorted_[k]);
      }
    });
  }

  int segments_per_cell() const { return spc_; }
  int bins() const { return nx_ * ny_; }
  double bin_size() const { return h_; }
  // Longest segment + reach: segments whose midpoints are farther apart cannot touch.
  double bin_reach() const { return reach_; }

 private:
  // Calls fn(k) for every slot k of the sorted arrays in the 3x3 bins around segment s.
  template <class Fn>
  void for_each_slot(int s, Fn&& fn) const {
    const int bx = bin_x_[s], by = bin_y_[s];
    for (int dy = -1; dy <= 1; ++dy) {
      int y = by + dy;
      if (!wrap_y(y)) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        int x = bx + dx;
        if (!wrap_x(x)) continue;
        const int b = y * nx_ + x;
        for (int k = start_[b]; k < start_[b + 1]; ++k) fn(k);
        if (nx_ == 1) break;
      }
      if (ny_ == 1) break;
    }
  }

  bool wrap_x(int& x) const { return wrap(x, nx_); }
  bool wrap_y(int& y) const { return wrap(y, ny_); }
  bool wrap(int& v, int n) const {
    if (periodic_) {  // v is at most one bin outside [0, n)
      if (v < 0) v += n; else if (v >= n) v -= n;
      return true;
    }
    return v >= 0 && v < n;
  }

  bool periodic_ = false;
  int nx_ = 1, ny_ = 1, spc_ = 0;
  double h_ = 0, reach_ = 0, box_ = 0, half_box_ = 0;
  std::vector<int> bin_x_, bin_y_, start_, sorted_, bin_of_;
  std::vector<double> mx_, my_, mx_sorted_, my_sorted_;  // midpoints (wrapped when periodic)
  std::vector<double> mz_, mz_sorted_;                    // 3D only: midpoint heights
};

}  // namespace myxo
