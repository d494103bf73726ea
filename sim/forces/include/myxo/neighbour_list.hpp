#pragma once
// Verlet list over the broad phase (docs/MODEL.md D73): the NeighbourGrid is built with its
// reach widened by a skin and kept, with the pairs it finds, until some particle has moved more
// than half the skin from where it was at that build. Two segments within `reach` of each other
// now were within reach + skin then (each end moved less than skin/2), so the kept grid and pairs
// hold every pair the fresh grid would: a superset, never a miss. The narrow phase then solves
// exactly the same contacts, so forces and trajectories do not depend on when the list was built.
// The pairs are filtered at the build (NUMERICS "Kernel cost"): a pair is kept only if its two
// segments' bounding boxes then were within reach + skin of each other along every axis (every
// point of a segment moved less than skin/2, so a gap between them shrank by less than skin) and
// it is not two segments of one cell fewer than `same_cell_gap` apart along it (the pairs a term
// never solves).
#include <utility>
#include <vector>

#include "myxo/neighbour_grid.hpp"
#include "myxo/population.hpp"

namespace myxo {

class NeighbourList {
 public:
  // 0.2 um: measured against 0.1 and 0.4 um on Movie 2.6 (docs/MODEL.md D73).
  static constexpr double kDefaultSkin = 0.2e-6;  // m

  // One candidate pair seen from segment s: the other segment q and its first particle row.
  struct Partner {
    int q, row;
  };

  explicit NeighbourList(double skin = kDefaultSkin) : skin_(skin) {}

  // Makes grid() (and, with pairs, the partner lists) a broad phase valid at r for `reach`:
  // rebuilt at r with reach + skin if the shape of r, reach or box changed or a particle is more
  // than skin/2 from its position at the last build (minimum image in a periodic box), else
  // kept. Returns whether it rebuilt. same_cell_gap (pairs only): segments i, j of one cell with
  // |i - j| < same_cell_gap are left out of the pairs (1: none but a segment with itself).
  bool update(const Population& pop, const Positions& r, double reach, double box, bool pairs,
              int same_cell_gap = 1);

  const NeighbourGrid& grid() const { return grid_; }
  // Partners q > s of segment s: each pair listed once, under its lower segment id (the
  // canonical order the narrow phase solves it in). Only after update(..., pairs = true).
  const Partner* begin(int s) const { return partners_.data() + start_[static_cast<size_t>(s)]; }
  const Partner* end(int s) const { return partners_.data() + start_[static_cast<size_t>(s) + 1]; }
  bool has_pairs() const { return has_pairs_; }

  long builds() const { return builds_; }
  size_t pairs() const { return partners_.size(); }

 private:
  bool moved_too_far(const Positions& r, double box) const;
  template <int D>
  void build_pairs(const Population& pop, const Positions& r);

  double skin_;
  NeighbourGrid grid_;
  Positions ref_;  // positions at the last build
  double reach_ = -1, box_ = 0;
  bool has_pairs_ = false;
  int gap_ = 1;  // same_cell_gap of the pairs
  std::vector<int> start_;
  std::vector<Partner> partners_;
  // build_pairs: per block of cells, (lower id, partner) in the order found
  std::vector<std::vector<std::pair<int, Partner>>> found_;
  std::vector<int> fill_;  // build_pairs: the next slot per segment
  long builds_ = 0;
};

}  // namespace myxo
