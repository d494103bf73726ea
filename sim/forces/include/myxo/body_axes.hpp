#pragma once
// Per-particle body axes: the unit tangent t (direction of motion, thesis 2.2 "Engine forces")
// and the unit normal n (t rotated by pi/2), read by the engines, the drag and the lateral
// restriction. In 3D (thesis 6.2, docs/MODEL.md D27) two normals: n = normalize(z x t), the
// horizontal one (x instead of z for a vertical t), and b = t x n.
#include "myxo/params.hpp"
#include "myxo/population.hpp"

namespace myxo {

struct BodyAxes {
  Positions t, n;
  Positions b;  // 3D only (empty in 2D)
};

// Tangents and normals of cells [first, last). Chapter 2: t_i along -k^e (l_{i-1} + l_i).
// Chapter 3 (Fig 3.2): towards the particle in front, -k^e l_{i-1} or -k^e l_i (docs/MODEL.md
// D15). Ends (both): -k^e l_1 and -k^e l_{N-1}. out.t, out.n (and out.b in 3D) have r's shape.
void compute_body_axes(const Population& pop, const Positions& r, int first, int last, BodyAxes& out,
                       Rules rules = Rules::Chapter2);

}  // namespace myxo
