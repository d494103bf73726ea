#pragma once
// Potential energy of the conservative force terms (J), one function per term: the forces of
// LinearSpring, AngularSpring and BendingLimiter are exactly minus the gradients of these
// energies, and SegmentContact's are minus the gradient of the sum of its
// SegmentContact::segment_energy (each contact's (1/2) k^c (W - d)^2, half to each segment)
// with the thesis's contact rule; with contacts.parallel = "interval" not within 10 degrees of
// parallel, where the force is moved off the closest points (docs/MODEL.md D20).
// Used by the overdamped power balance (myxo/power_balance.hpp, docs/NUMERICS.md). Each function
// sums over the cells [first, last) in a fixed order.
#include "myxo/population.hpp"

namespace myxo {

// sum_i (1/2) k^l (|l_i| - l0)^2 over the springs l_i = r_{i+1} - r_i.
double linear_spring_energy(const Population& pop, const Positions& r, double k_l, double l0, int first, int last);
// sum_i (1/2) k^a alpha_i^2, alpha_i = atan2(l_i x l_{i+1}, l_i . l_{i+1}) (docs/MODEL.md D3).
double angular_spring_energy(const Population& pop, const Positions& r, double k_a, int first, int last);
// sum_i (1/2) k^c (reach - |r_i - r_{i+2}|)^2 over the pairs closer than reach (Chapter 2
// limiter; reach = min(W, l0), docs/MODEL.md D23).
double bending_limiter_energy(const Population& pop, const Positions& r, double k_c, double reach, int first,
                              int last);

// Potential energy split by term, J.
struct EnergyTerms {
  double linear = 0, angular = 0, contact = 0, limiter = 0;
  double total() const { return linear + angular + contact + limiter; }
};

}  // namespace myxo
