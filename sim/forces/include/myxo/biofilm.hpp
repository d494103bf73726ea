#pragma once
// Biofilm membership of the 3D model (thesis 6.2, docs/MODEL.md D66). A particle is in the biofilm
// if it touches the substratum (r_z < W/2 + d_e, a "root") or is joined to a root by a chain of
// direct contacts between particles. Two particles are in direct contact when their segments
// (eligible for collision detection: of different cells, or of one cell at least `gap` segments
// apart) come closer than W + d_e: both particles of a segment if its closest point is interior
// (0 < P < 1), only particle i at P = 0, only i+1 at P = 1. In a chain ... -> A3 -> A2 -> A1 ->
// ..., A1 and A3 of the same cell must be at least three particles apart (separated by at least
// two other particles). Computed as a breadth-first search over directed contacts (a state is
// the contact A2 -> A1, entered from A3): the set reached is unique, so the result does not
// depend on the search order (deterministic for any thread count). Pairs come from the broad
// phase (never all pairs), searched only from segments with a non-root particle (a pair of four
// roots adds nothing), each pair solved in its canonical order (lower segment id first).
#include <cstdint>
#include <utility>
#include <vector>

#include "myxo/neighbour_grid.hpp"

namespace myxo {

struct BiofilmRule {
  double W = 0.5e-6;      // cell width, m
  double d_e = 0.05e-6;   // the largest separation of a contact and of the substratum, m
  double box = 0;         // periodic side (m), 0: open plane
  int gap = 2;            // segments i, j of one cell with |i - j| < gap are never in contact
};

class Biofilm {
 public:
  explicit Biofilm(const BiofilmRule& rule) : rule_(rule) {}
  // in[p] = 1 when particle p is in the biofilm at r (3 columns), else 0. grid: built at r with a
  // reach of at least W + d_e.
  void compute(const Population& pop, const Positions& r, const NeighbourGrid& grid, std::vector<uint8_t>& in);
  // The direct contacts of the last compute() that have at least one non-root end (i < j), for tests.
  const std::vector<std::pair<int, int>>& contacts() const { return edges_; }

 private:
  BiofilmRule rule_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<std::vector<std::pair<int, int>>> found_;  // per block of cells, before the sort
  std::vector<int> start_, nbr_, queue_;
  std::vector<uint8_t> seen_;
};

}  // namespace myxo
