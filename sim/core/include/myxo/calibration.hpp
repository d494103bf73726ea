#pragma once
// Bending stiffness B (J*m) of a model cell from its angular spring stiffness
// k^a (N*m), by the cantilever procedure of thesis 2.2 "Analysis of results":
// clamp one end, load the free end with a small normal force F, relax to
// equilibrium and take B = (F/dz) (L - W)^3 / 3.
#include "myxo/params.hpp"

namespace myxo {

struct CantileverResult {
  double B;           // bending stiffness, J*m
  double force;       // applied tip force, N
  double deflection;  // tip deflection, m
};

// Simulates the clamped cantilever (particles 0 and 1 fixed) with the cell's
// linear and angular springs. `k_a` overrides cell.k_a.
CantileverResult calibrate_bending(const CellParams& cell, double k_a);
// B is linear in k^a in the small-deflection regime: k^a for a wanted B.
double angular_stiffness_for_bending(const CellParams& cell, double B);

}  // namespace myxo
