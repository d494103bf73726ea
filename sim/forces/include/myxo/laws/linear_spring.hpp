#pragma once
#include "myxo/force_law.hpp"

namespace myxo {

// Hooke's law along each spring l_i = r_{i+1} - r_i (thesis 2.2). The force on particle i is
// +k^l (|l_i| - l0) l_i/|l_i| (the thesis prints a minus sign: a typo, docs/MODEL.md D1).
// Energy sum_i (1/2) k^l (|l_i| - l0)^2. Key: cell.k_linear. Always needed.
class LinearSpring final : public ForceTerm {
 public:
  LinearSpring(double k_l, double l0) : k_(k_l), l0_(l0) {}
  std::string name() const override { return "LinearSpring"; }
  int chain_reach() const override { return 1; }  // the springs to i - 1 and i + 1 (a zero-length one, degenerate: further)
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
 private:
  double k_, l0_;
};

}  // namespace myxo
