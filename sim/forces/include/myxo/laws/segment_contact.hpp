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
  // Each pair is solved once, in prepare() (or, without it, in add() for the whole population),
  // and its force written to both segments; every segment sums its contacts in ascending order of
  // the other segment's id, whatever the broad phase and thread count (docs/MODEL.md D40).
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  void prepare(const ForceContext& ctx) override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
  bool needs_grid() const override { return true; }
  double reach() const override { return W_; }
  bool uses_pairs() const override { return true; }  // the Verlet list's pairs (D73)
  int pair_gap() const override { return gap_; }
  // Strain energy per segment of cells [first, last) (thesis 5.2): each contact's
  // (1/2) k^c (W - d)^2 split half to each of its two segments. out has cells*(N-1) entries.
  bool segment_energy(const ForceContext& ctx, int first, int last, std::vector<double>& out) const override;
  // Each contact as a pair k^c (W - d) along the force's direction, at the (1-P), P split
  // (CellStiffness::add_pair; docs/MODEL.md D74).
  bool add_cell_stiffness(const ForceContext& ctx, int first, int last, CellStiffness& K) const override;
 private:
  // Calls fn(own segment id, own segment start row, whether it is segment 1 of the canonical
  // pair, closest points, a1, b1, a2, b2) for every contact of cell c's segments.
  // D: the dimension (2 or 3), a template so that each has its own loop.
  template <int D, class Fn>
  void for_each_contact(const ForceContext& ctx, int c, Fn&& fn) const;
  template <int D>
  bool chapter3_keeps(const ForceContext& ctx, int p1, int i1, int p2, int i2, const VecD<D>& shift, double s,
                      double t) const;
  // One contact between segments s < q: force f on s (-f on q), acting at parameter w_s of s and
  // w_q of q (the (1-P), P split over the segment ends).
  struct Contact {
    int s, q;
    double w_s, w_q, f[3];
  };
  // The contacts of one evaluation, by block of cells: own_begin/own_end[x], the range of the
  // contacts segment x found in its block's list; rev[rev_start[x]..rev_start[x+1]): those the
  // other segment found.
  struct ContactList {
    std::vector<std::vector<Contact>> block;
    std::vector<int> own_begin, own_end, rev_start, rev_fill;
    std::vector<const Contact*> rev;
    const double* built_for = nullptr;  // ctx.r.data() of the evaluation it was built at
    long rows = 0;
  };
  // The narrow phase of one evaluation, compiled once per rule so that the default path carries
  // no test of the rule.
  template <int D, bool kInterval>
  void build_list(const ForceContext& ctx, ContactList& list) const;
  template <int D>
  void apply(const ForceContext& ctx, const ContactList& list, int first, int last, Positions& F) const;
  // Calls fn(segment x, its first row px, contact, x is its segment 1) for every contact of the
  // segments of cells [first, last), per segment in ascending order of the other segment's id.
  template <class Fn>
  void for_each_sorted(const ContactList& L, int N, int first, int last, Fn&& fn) const;
  // The list at ctx.r: list_ if prepare() built it there, else a new one in `local`.
  const ContactList& list_at(const ForceContext& ctx, ContactList& local) const;
  ContactList list_;
  double k_, W_, box_;
  bool chapter3_, interval_;
  int gap_;
};

// The smallest index distance at which two segments of one straight cell at rest are W or more
// apart: |i - j| - 1 rest lengths l0 lie between them (docs/MODEL.md D23). 2 (adjacent segments
// only) for l0 >= W, the thesis's cells; 5 for N = 30.
int same_cell_gap(double W, double l0);

}  // namespace myxo
