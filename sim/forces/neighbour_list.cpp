#include "myxo/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "myxo/cell_blocks.hpp"
#include "myxo/segment.hpp"

namespace myxo {

namespace {

// Whether some particle of r (n rows of D coordinates, row-major) is more than sqrt(lim2) from its
// row of ref. The displacement is taken per coordinate as in the general loop this replaces
// (minimum image in x, y when periodic: whole cells are shifted by the box, wrap_cells_into_box).
// First without the minimum image, over blocks of rows with no branch in the loop (vectorised);
// only a block in which some row seems to have moved too far (or is not finite) is checked again
// with it, row by row, so the answer is exactly the row-by-row one.
template <int D>
bool any_beyond(const double* __restrict r, const double* __restrict ref, Eigen::Index n, double lim2, double box) {
  const double half = 0.5 * box;
  const auto beyond = [&](Eigen::Index p) {
    double d2 = 0;
    for (int k = 0; k < D; ++k) {
      double d = r[p * D + k] - ref[p * D + k];
      if (box > 0 && k < 2 && std::abs(d) > half) d -= box * std::nearbyint(d / box);
      d2 += d * d;
    }
    return !(d2 <= lim2);  // also a non-finite position
  };
  constexpr Eigen::Index kRows = 64;
  for (Eigen::Index p0 = 0; p0 < n; p0 += kRows) {
    const Eigen::Index p1 = std::min(n, p0 + kRows);
    bool suspect = false;
    for (Eigen::Index p = p0; p < p1; ++p) {
      double d2 = 0;
      for (int k = 0; k < D; ++k) {
        const double d = r[p * D + k] - ref[p * D + k];
        d2 += d * d;
      }
      suspect |= !(d2 <= lim2);
    }
    if (suspect)
      for (Eigen::Index p = p0; p < p1; ++p)
        if (beyond(p)) return true;
  }
  return false;
}

}  // namespace

bool NeighbourList::moved_too_far(const Positions& r, double box) const {
  if (ref_.rows() != r.rows() || ref_.cols() != r.cols()) return true;
  const double lim2 = 0.25 * skin_ * skin_;
  if (r.cols() == 2) return any_beyond<2>(r.data(), ref_.data(), r.rows(), lim2, box);
  if (r.cols() == 3) return any_beyond<3>(r.data(), ref_.data(), r.rows(), lim2, box);
  return true;
}

// The grid's candidates of each segment, kept if their bounding boxes (minimum image) are within
// reach + skin of each other along every axis, with the grid's relative margin, and they are not
// near along one cell. Boxes, not closest points: the test has no division, and in the first
// seconds of a random start the list is rebuilt often (NUMERICS "The Verlet list's pairs").
// A non-finite coordinate fails no comparison, so such a pair is kept, as the narrow phase sees it.
// Blocks of cells search in parallel (search_cell_blocks); they are filed in block order, so the
// partners are in the order one thread finds them, for any thread count.
template <int D>
void NeighbourList::build_pairs(const Population& pop, const Positions& r) {
  using V = VecD<D>;
  const int spc = pop.N - 1, cells = pop.cells(), nseg = cells * spc;
  const double lim = (reach_ + skin_) * NeighbourGrid::kMargin;
  search_cell_blocks(cells, spc, found_, [&](int s, std::vector<std::pair<int, Partner>>& found) {
    const int cs = s / spc, is = s - cs * spc, ps = pop.segment_row(s);
    const V a1 = at<D>(r, ps), b1 = at<D>(r, ps + 1);
    grid_.for_each_candidate_once<D>(s, [&](int q) {
      if (q == s) return;
      const int cq = q / spc, iq = q - cq * spc;
      if (cq == cs && std::abs(is - iq) < gap_) return;
      const int pq = pop.segment_row(q);
      const V shift = periodic_shift<D>(a1, at<D>(r, pq), box_);
      const V a2 = at<D>(r, pq) + shift, b2 = at<D>(r, pq + 1) + shift;
      // The two bounding boxes farther apart than reach + skin along some axis: no point of one
      // comes within reach of the other while every point moves less than skin/2.
      if (boxes_farther_than<D>(a1, b1, a2, b2, lim)) return;
      if (s < q) {
        found.push_back({s, {q, pq}});
      } else {
        found.push_back({q, {s, ps}});
      }
    });
  });
  // Each pair under its lower id, in the order found (a counting sort).
  start_.assign(static_cast<size_t>(nseg) + 1, 0);
  for (const auto& found : found_)
    for (const auto& f : found) ++start_[static_cast<size_t>(f.first) + 1];
  for (int s = 0; s < nseg; ++s) start_[static_cast<size_t>(s) + 1] += start_[static_cast<size_t>(s)];
  partners_.resize(static_cast<size_t>(start_.back()));
  std::vector<int>& fill = fill_;
  fill.assign(start_.begin(), start_.end() - 1);
  for (const auto& found : found_)
    for (const auto& [lo, partner] : found) partners_[static_cast<size_t>(fill[static_cast<size_t>(lo)]++)] = partner;
}

bool NeighbourList::update(const Population& pop, const Positions& r, double reach, double box, bool pairs,
                           int same_cell_gap) {
  if (reach == reach_ && box == box_ && (has_pairs_ || !pairs) && (!pairs || same_cell_gap == gap_) &&
      !moved_too_far(r, box))
    return false;
  grid_.build(pop, r, reach + skin_, box);
  ref_ = r;
  reach_ = reach;
  box_ = box;
  has_pairs_ = pairs;
  gap_ = same_cell_gap;
  if (pairs) {
    if (r.cols() == 3)
      build_pairs<3>(pop, r);
    else
      build_pairs<2>(pop, r);
  } else {
    start_.clear();
    partners_.clear();
  }
  ++builds_;
  return true;
}

}  // namespace myxo
