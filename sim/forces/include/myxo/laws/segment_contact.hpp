#pragma once
#include <vector>

#include "myxo/force_law.hpp"
#include "myxo/segment.hpp"

namespace myxo {

// Segment-segment collisions between non-adjacent segments (thesis 2.2): k^c (W - d) along the
// closest points' line (2D or 3D closest points, thesis 6.2), split (1-P), P over the segment ends. Energy: each contact's
// (1/2) k^c (W - d)^2, half to each segment (thesis 5.2), with the thesis's contact rule (the
// interval rule is not conservative within 10 degrees of parallel, D20). Keys: cell.k_contact,
// contacts.enabled, contacts.parallel; model.rules (core) picks the Chapter 3 rules. Needed when
// contacts.enabled. Reads the broad phase.
class SegmentContact final : public ForceTerm {
 public:
  // chapter3: the improved rules of thesis 3.2 (Fig 3.3): no doubled force at a shared
  // endpoint and no end-to-end contact next to a lateral one.
  // parallel: where the force acts on nearly parallel segments (docs/MODEL.md D20): the thesis's
  // closest points, or the middle of their overlap blended into them (`interval_contact`).
  // gap: segments i, j of one cell with |i - j| < gap are never in contact (same_cell_gap).
  SegmentContact(double k_c, double W, double box, bool chapter3 = false,
                 ParallelContacts parallel = ParallelContacts::Thesis, int gap = 2)
      : k_(k_c), W_(W), box_(box), chapter3_(chapter3), interval_(parallel == ParallelContacts::Interval),
        gap_(gap) {}
  std::string name() const override { return "SegmentContact"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
  bool needs_grid() const override { return true; }
  double reach() const override { return W_; }
  // Strain energy per segment of cells [first, last) (thesis 5.2): each contact's
  // (1/2) k^c (W - d)^2 split half to each of its two segments. out has cells*(N-1) entries.
  bool segment_energy(const ForceContext& ctx, int first, int last, std::vector<double>& out) const override;
 private:
  // Calls fn(own segment id, own segment start row, whether it is segment 1 of the canonical
  // pair, closest points, a1, b1, a2, b2) for every contact of cell c's segments.
  // D: the dimension (2 or 3), a template so that each has its own loop.
  template <int D, class Fn>
  void for_each_contact(const ForceContext& ctx, int c, Fn&& fn) const;
  // The force loop, compiled once per rule so that the default path carries no test of the rule.
  template <int D, bool kInterval>
  void add_forces(const ForceContext& ctx, int first, int last, Positions& F) const;
  template <int D>
  bool chapter3_keeps(const ForceContext& ctx, int p1, int i1, int p2, int i2, const VecD<D>& shift, double s,
                      double t) const;
  double k_, W_, box_;
  bool chapter3_, interval_;
  int gap_;
};

// The smallest index distance at which two segments of one straight cell at rest are W or more
// apart: |i - j| - 1 rest lengths l0 lie between them (docs/MODEL.md D23). 2 (adjacent segments
// only) for l0 >= W, the thesis's cells; 5 for N = 30.
int same_cell_gap(double W, double l0);

}  // namespace myxo
