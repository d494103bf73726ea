#pragma once
#include "myxo/force_law.hpp"

namespace myxo {

// Short-range guiding, case (a) of thesis 5.2 (Fig 5.1): head-to-tail adhesion. Between the head
// segment of one cell (the segment at its leading pole) and the tail segment of another or the
// same cell, at a smallest distance W < d < W + d_g (docs/MODEL.md D28: d_g is the gap between the
// surfaces), the collision response works in reverse: k^g (d - W) attracting, k^g = F^g_max / d_g
// (so F^g_max at the outer edge), split (1-P), P over each segment's ends, equal and opposite on
// the two cells. Keys: guiding.head_tail_adhesion, guiding.max_force, guiding.distance (their
// values live in ModelParams::law_values). Needed when guiding.head_tail_adhesion is true. Reads
// the broad phase out to W + d_g. No energy: the force drops from F^g_max to 0 at W + d_g.
class HeadTailAdhesion final : public ForceTerm {
 public:
  HeadTailAdhesion(double F_max, double d_g, double W, double box)
      : k_(F_max / d_g), d_g_(d_g), W_(W), box_(box) {}
  std::string name() const override { return "HeadTailAdhesion"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  bool needs_grid() const override { return true; }
  double reach() const override { return W_ + d_g_; }
 private:
  // The force on the head segment of the pair (head segment first row h, tail segment first row
  // t); zero outside W < d < W + d_g. s, u: the closest points' parameters on head and tail.
  template <int D>
  VecD<D> pair_force(const Positions& r, int h, int t, double& s, double& u) const;
  template <int D>
  void add_forces(const ForceContext& ctx, int first, int last, Positions& F) const;
  double k_, d_g_, W_, box_;
};

}  // namespace myxo
