#pragma once
#include "myxo/force_law.hpp"

namespace myxo {

// Lateral restriction (thesis 3.2): particles outside the free leading tip of N_f particles get
// a normal drag drag_ratio * zeta^t (AnisotropicDrag), unless the normal force on them exceeds
// F_c or an angular spring they belong to bends past alpha_c. It acts on the mobility, not as a
// force: its law has keys (restriction.*) but no force term. Re-evaluated between accepted steps
// by the Simulation, from the forces at the accepted state.
class LateralRestriction {
 public:
  explicit LateralRestriction(const RestrictionParams& p) : p_(p) {}
  // Sets pop.restricted from the forces F (N) and body axes at pop.r; true if any flag changed.
  bool update(Population& pop, const Positions& F, const BodyAxes& axes) const;
 private:
  RestrictionParams p_;
};

}  // namespace myxo
