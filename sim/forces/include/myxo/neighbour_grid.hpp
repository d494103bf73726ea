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
  // box > 0: periodic square of that side; box <= 0: open plane.
  void build(const Population& pop, const Positions& r, double reach, double box);

  // Calls fn(q) for every segment q in the 3x3 bins around segment s (s included).
  template <class Fn>
  void for_each_near(int s, Fn&& fn) const {
    const int bx = bin_x_[s], by = bin_y_[s];
    for (int dy = -1; dy <= 1; ++dy) {
      int y = by + dy;
      if (!wrap_y(y)) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        int x = bx + dx;
        if (!wrap_x(x)) continue;
        const int b = y * nx_ + x;
        for (int k = start_[b]; k < start_[b + 1]; ++k) fn(sorted_[k]);
        if (nx_ == 1) break;
      }
      if (ny_ == 1) break;
    }
  }

  int segments_per_cell() const { return spc_; }
  int bins() const { return nx_ * ny_; }
  double bin_size() const { return h_; }
  // Longest segment + reach: segments whose midpoints are farther apart cannot touch.
  double bin_reach() const { return reach_; }

 private:
  bool wrap_x(int& x) const { return wrap(x, nx_); }
  bool wrap_y(int& y) const { return wrap(y, ny_); }
  bool wrap(int& v, int n) const {
    if (periodic_) {
      v = (v % n + n) % n;
      return true;
    }
    return v >= 0 && v < n;
  }

  bool periodic_ = false;
  int nx_ = 1, ny_ = 1, spc_ = 0;
  double h_ = 0, reach_ = 0;
  std::vector<int> bin_x_, bin_y_, start_, sorted_, bin_of_;
};

}  // namespace myxo
