#pragma once
#include "myxo/force_law.hpp"

namespace myxo {

// Torques k^a alpha_i about r_{i+1} on particles i and i+2 (thesis 2.2); energy
// sum_i (1/2) k^a alpha_i^2 with alpha_i = atan2(l_i x l_{i+1}, l_i . l_{i+1}) (D3). Keys:
// cell.k_angular, or cell.bending (B, converted to k^a by the cantilever of thesis 2.2,
// calibration.hpp). Needed when N >= 3 and k^a > 0.
class AngularSpring final : public ForceTerm {
 public:
  // l_min: shortest lever arm (docs/MODEL.md D24); 0 = the thesis's 1 / |l| at any length.
  explicit AngularSpring(double k_a, double l_min = 0) : k_(k_a), l_min2_(l_min * l_min) {}
  std::string name() const override { return "AngularSpring"; }
  int chain_reach() const override { return 2; }  // the bends at i - 1, i, i + 1, each of three particles
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
 private:
  double k_, l_min2_;
};

}  // namespace myxo
