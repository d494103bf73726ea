#pragma once
// Broad phase: a uniform cell grid over segment midpoints, with periodic wrap in a periodic box.
// The bins follow the (kLong + 1)-th longest segment, not the longest (docs/NUMERICS.md "Kernel
// cost", MODEL.md D41): the kLong longest segments, if longer than 1.5x the mean, are "long" and
// kept apart, so one wildly stretched spring of a trial stage does not make every bin huge.
// Two segments within `reach` of each other have midpoints closer than their half lengths +
// reach; for two short ones that is at most the bin size, so the 3x3 bins around a segment hold
// every short candidate; a long segment looks in the bins its half length + reach spans, and
// every segment looks at the (few) long ones. Building is O(segments); never all pairs.
#include <algorithm>
#include <vector>

#include "myxo/population.hpp"

namespace myxo {

class NeighbourGrid {
 public:
  static constexpr int kLong = 32;  // at most this many segments are "long"
  static constexpr double kMargin = 1 + 1e-9;  // relative margin of the pre-filter and the bins

  // box > 0: periodic square of that side; box <= 0: open plane. r has 2 or 3 columns; the bins
  // are in x, y (in 3D: the substrate plane). members (ascending segment ids, nullptr: all): only
  // these segments are binned and found, and only they may be visited (the bins, the long
  // segments and the statistics that size them are theirs alone; HeadTailGuiding's end segments).
  void build(const Population& pop, const Positions& r, double reach, double box,
             const std::vector<int>* members = nullptr);

  // Calls fn(q) for every segment q that may come within the reach of segment s (s included):
  // the short segments in s's bins, then the long ones. No geometric filter.
  template <class Fn>
  void for_each_near(int s, Fn&& fn) const {
    for_each_slot<false>(s, [&](int k) { fn(sorted_[k]); }, [&](int l) { fn(long_[l]); });
  }

  // Like for_each_near, but only for segments whose midpoint lies within the two half lengths +
  // reach of s's midpoint (minimum image): the cheap pre-filter of the narrow phase, reading only
  // the grid's own contiguous arrays. D = 3: the distance includes dz (the bins are in x, y only;
  // z is never periodic). D must be the dimension built with.
  template <int D = 2, class Fn>
  void for_each_candidate(int s, Fn&& fn) const {
    visit<D, false>(s, fn);
  }
  // Like for_each_candidate, but over all s every pair {s, q} is visited from exactly one of its
  // two segments (q may be below s), in no particular order: the short pairs from the half of the
  // 3x3 stencil ahead of s (its own bin: later slots only), a pair with a long segment from the
  // lower id. For solving each pair once.
  template <int D = 2, class Fn>
  void for_each_candidate_once(int s, Fn&& fn) const {
    visit<D, true>(s, fn);
  }

  int segments_per_cell() const { return spc_; }
  int bins() const { return nx_ * ny_; }
  double bin_size() const { return h_; }
  int long_segments() const { return static_cast<int>(long_.size()); }

 private:
  template <int D, bool kOnce, class Fn>
  void visit(int s, Fn& fn) const {
    const double x = mx_[s], y = my_[s], hs = hl_[s];
    [[maybe_unused]] double z = 0;
    if constexpr (D == 3) z = mz_[s];
    const auto near = [&](double qx, double qy, [[maybe_unused]] double qz, double qh) {
      double dx = qx - x, dy = qy - y;
      if (periodic_) {
        if (dx > half_box_) dx -= box_; else if (dx < -half_box_) dx += box_;
        if (dy > half_box_) dy -= box_; else if (dy < -half_box_) dy += box_;
      }
      // Symmetric in s and q, and with a margin: a pair at the reach (two collinear segments of a
      // straight cell, l0 = W apart) is left to the narrow phase, whichever side visits it.
      const double lim = ((hs + qh) + reach_) * kMargin;
      if constexpr (D == 2) {
        return dx * dx + dy * dy < lim * lim;
      } else {
        const double dz = qz - z;
        return dx * dx + dy * dy + dz * dz < lim * lim;
      }
    };
    for_each_slot<kOnce>(
        s,
        [&](int k) {
          if (near(mx_sorted_[k], my_sorted_[k], D == 3 ? mz_sorted_[k] : 0.0, hl_sorted_[k])) fn(sorted_[k]);
        },
        [&](int l) {
          const int q = long_[l];
          if (near(mx_[q], my_[q], D == 3 ? mz_[q] : 0.0, hl_[q])) fn(q);
        });
  }

  // Calls slot(k) for every slot k of the sorted (short) arrays in the bins around segment s
  // (3x3 for a short s; the span of a long one), then lng(l) for every long segment l.
  // kOnce: each pair from one side only (for_each_candidate_once).
  template <bool kOnce, class Slot, class Long>
  void for_each_slot(int s, Slot&& slot, Long&& lng) const {
    const int k = span_[s];
    const int bx = bin_x_[s], by = bin_y_[s];
    if (kOnce && k == 1 && slot_of_[s] >= 0) {  // a short segment: own bin after s, 4 bins ahead
      for (int kk = slot_of_[s] + 1; kk < start_[by * nx_ + bx + 1]; ++kk) slot(kk);
      static constexpr int kAhead[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
      const bool one = nx_ == 1 && ny_ == 1;  // (periodic boxes have nx, ny = 1 or >= 3)
      for (int a = 0; a < (one ? 0 : 4); ++a) {
        int x = bx + kAhead[a][0], y = by + kAhead[a][1];
        if (!wrap(x, nx_) || !wrap(y, ny_)) continue;
        const int b = y * nx_ + x;
        for (int kk = start_[b]; kk < start_[b + 1]; ++kk) slot(kk);
      }
      for (int l = 0; l < static_cast<int>(long_.size()); ++l)
        if (long_[l] > s) lng(l);
      return;
    }
    const bool all_y = periodic_ && 2 * k + 1 >= ny_, all_x = periodic_ && 2 * k + 1 >= nx_;
    const int y0 = all_y ? 0 : (periodic_ ? by - k : std::max(0, by - k));
    const int y1 = all_y ? ny_ - 1 : (periodic_ ? by + k : std::min(ny_ - 1, by + k));
    const int x0 = all_x ? 0 : (periodic_ ? bx - k : std::max(0, bx - k));
    const int x1 = all_x ? nx_ - 1 : (periodic_ ? bx + k : std::min(nx_ - 1, bx + k));
    for (int yy = y0; yy <= y1; ++yy) {
      const int y = yy < 0 ? yy + ny_ : (yy >= ny_ ? yy - ny_ : yy);
      for (int xx = x0; xx <= x1; ++xx) {
        const int x = xx < 0 ? xx + nx_ : (xx >= nx_ ? xx - nx_ : xx);
        const int b = y * nx_ + x;
        int k0 = start_[b];
        const int k1 = start_[b + 1];
        if constexpr (kOnce)  // a long s: the pairs with larger ids (ascending within a bin)
          k0 = static_cast<int>(std::upper_bound(sorted_.begin() + k0, sorted_.begin() + k1, s) - sorted_.begin());
        for (int kk = k0; kk < k1; ++kk) slot(kk);
      }
    }
    for (int l = 0; l < static_cast<int>(long_.size()); ++l)
      if (!kOnce || long_[l] > s) lng(l);
  }

  // v is at most one bin outside [0, n): wrapped when periodic, else whether it is inside.
  bool wrap(int& v, int n) const {
    if (periodic_) {
      if (v < 0) v += n; else if (v >= n) v -= n;
      return true;
    }
    return v >= 0 && v < n;
  }

  bool periodic_ = false;
  int nx_ = 1, ny_ = 1, spc_ = 0;
  double h_ = 0, reach_ = 0, box_ = 0, half_box_ = 0;
  std::vector<int> bin_x_, bin_y_, span_, start_, sorted_, long_;  // sorted_: short segments by bin
  std::vector<int> slot_of_, bin_of_;                              // by segment (-1: long)
  std::vector<double> mx_, my_, mz_, hl_;                           // by segment: midpoint, half length
  std::vector<double> mx_sorted_, my_sorted_, mz_sorted_, hl_sorted_;  // the same by slot (short only)
  std::vector<double> len_, scratch_;                                // build's scratch
};

}  // namespace myxo
