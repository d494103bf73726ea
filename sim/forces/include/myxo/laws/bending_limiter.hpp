#pragma once
#include "myxo/force_law.hpp"

namespace myxo {

// Chapter 2 limiter (thesis 2.2): pushes r_i and r_{i+2} apart with k^c (reach - d) when closer
// than `reach`: W in the thesis (l0 = W), min(W, l0) in general, which keeps its bend threshold of
// 120 degrees (D23). Energy sum (1/2) k^c (reach - d)^2. Key: contacts.bending_limiter, a switch
// of its own (D25: default on when contacts.enabled, off otherwise). Needed with Chapter 2
// rules and N >= 3.
class BendingLimiter final : public ForceTerm {
 public:
  BendingLimiter(double k_c, double reach) : k_(k_c), reach_(reach) {}
  std::string name() const override { return "BendingLimiter"; }
  int chain_reach() const override { return 2; }  // r_i against r_(i-2) and r_(i+2)
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
 private:
  double k_, reach_;
};

// BendingLimiter's reach: min(W, l0), and exactly W when l0 = W within rounding (D23).
double limiter_reach(double W, double l0);

}  // namespace myxo
