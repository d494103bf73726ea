#include "myxo/biofilm.hpp"

#include <algorithm>
#include <cstdlib>

#include "myxo/cell_blocks.hpp"
#include "myxo/segment.hpp"

namespace myxo {

void Biofilm::compute(const Population& pop, const Positions& r, const NeighbourGrid& grid, std::vector<uint8_t>& in) {
  const int N = pop.N, spc = N - 1, n = pop.particles();
  in.assign(static_cast<size_t>(n), 0);
  edges_.clear();
  if (r.cols() != 3) {  // no substratum to leave: every particle is in
    std::fill(in.begin(), in.end(), 1);
    return;
  }
  const double top = 0.5 * rule_.W + rule_.d_e, reach = rule_.W + rule_.d_e, reach2 = reach * reach;
  for (int p = 0; p < n; ++p) in[static_cast<size_t>(p)] = r(p, 2) < top;  // roots
  // Direct contacts with a non-root end (a contact between two roots leads nowhere new): searched
  // from the segments with a non-root particle only, each with all its candidates (a pair of two
  // such segments is found from both sides; the duplicates go below), so a scene lying on the
  // substratum costs one pass over the particles. Blocks of cells search in parallel
  // (search_cell_blocks); the sort below makes the set's order independent of who found what.
  search_cell_blocks(pop.cells(), spc, found_, [&](int s, std::vector<std::pair<int, int>>& found) {
    const int cs = s / spc, i = s % spc, ps = cs * N + i;
    if (in[static_cast<size_t>(ps)] && in[static_cast<size_t>(ps) + 1]) return;
    grid.for_each_candidate<3>(s, [&](int q) {
      const int cq = q / spc, j = q % spc;
      if (q == s || (cq == cs && std::abs(i - j) < rule_.gap)) return;
      // The pair in its canonical order (lower segment id first, as SegmentContact): the closest
      // points of parallel segments depend on the order, so both visits must agree.
      const int p1 = s < q ? ps : cq * N + j, p2 = s < q ? cq * N + j : ps;
      const Eigen::Vector3d a1 = at<3>(r, p1), b1 = at<3>(r, p1 + 1);
      const Eigen::Vector3d shift = periodic_shift<3>(a1, at<3>(r, p2), rule_.box);
      const ClosestPointsD<3> cp = closest_points<3>(a1, b1, at<3>(r, p2) + shift, at<3>(r, p2 + 1) + shift);
      if (cp.dist2 >= reach2) return;
      // P = 0: particle i only; P = 1: i + 1 only; between: both.
      const int a_lo = cp.s == 1 ? p1 + 1 : p1, a_hi = cp.s == 0 ? p1 : p1 + 1;
      const int b_lo = cp.t == 1 ? p2 + 1 : p2, b_hi = cp.t == 0 ? p2 : p2 + 1;
      for (int a = a_lo; a <= a_hi; ++a)
        for (int b = b_lo; b <= b_hi; ++b)
          if (!(in[static_cast<size_t>(a)] && in[static_cast<size_t>(b)])) found.emplace_back(std::min(a, b), std::max(a, b));
    });
  });
  for (const auto& found : found_) edges_.insert(edges_.end(), found.begin(), found.end());
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
  // Adjacency (CSR): slot k of particle v is the directed contact v -> nbr_[k].
  start_.assign(static_cast<size_t>(n) + 1, 0);
  for (const auto& e : edges_) {
    ++start_[static_cast<size_t>(e.first) + 1];
    ++start_[static_cast<size_t>(e.second) + 1];
  }
  for (int p = 0; p < n; ++p) start_[static_cast<size_t>(p) + 1] += start_[static_cast<size_t>(p)];
  nbr_.resize(static_cast<size_t>(start_.back()));
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (const auto& e : edges_) {
    nbr_[static_cast<size_t>(fill[static_cast<size_t>(e.first)]++)] = e.second;
    nbr_[static_cast<size_t>(fill[static_cast<size_t>(e.second)]++)] = e.first;
  }
  // Breadth-first over directed contacts. Seeds: root -> non-root. A state (v -> w) continues to
  // (w -> x) unless v and x are of one cell fewer than three particles apart; roots end a chain
  // (every contact leaving a root is a seed already).
  seen_.assign(nbr_.size(), 0);
  queue_.clear();
  for (int v = 0; v < n; ++v) {
    if (!in[static_cast<size_t>(v)]) continue;
    for (int k = start_[static_cast<size_t>(v)]; k < start_[static_cast<size_t>(v) + 1]; ++k)
      if (!in[static_cast<size_t>(nbr_[static_cast<size_t>(k)])]) {
        seen_[static_cast<size_t>(k)] = 1;
        queue_.push_back(k);
      }
  }
  // The source of slot k: the particle whose slot range holds it (found by the queue's owner).
  std::vector<int> from(nbr_.size());
  for (int v = 0; v < n; ++v)
    for (int k = start_[static_cast<size_t>(v)]; k < start_[static_cast<size_t>(v) + 1]; ++k) from[static_cast<size_t>(k)] = v;
  std::vector<uint8_t> reached(static_cast<size_t>(n), 0);
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int k = queue_[head], v = from[static_cast<size_t>(k)], w = nbr_[static_cast<size_t>(k)];
    reached[static_cast<size_t>(w)] = 1;
    for (int k2 = start_[static_cast<size_t>(w)]; k2 < start_[static_cast<size_t>(w) + 1]; ++k2) {
      const int x = nbr_[static_cast<size_t>(k2)];
      if (seen_[static_cast<size_t>(k2)] || in[static_cast<size_t>(x)]) continue;
      if (x / N == v / N && std::abs(x % N - v % N) < 3) continue;  // the same cell, too close along it
      seen_[static_cast<size_t>(k2)] = 1;
      queue_.push_back(k2);
    }
  }
  for (int p = 0; p < n; ++p) in[static_cast<size_t>(p)] |= reached[static_cast<size_t>(p)];
}

}  // namespace myxo
