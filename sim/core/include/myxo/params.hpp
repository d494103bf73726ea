#pragma once
// Model parameters, all SI. Defaults are thesis Table 2.1 (Chapter 2).
#include <cstdint>
#include <map>
#include <string>

namespace myxo {

enum class EngineKind { Distributed, Rear };  // thesis 2.2 "Engine forces"

struct CellParams {
  double L = 5e-6;         // cell length, m
  double W = 0.5e-6;       // cell width, m
  int N = 10;              // particles per cell
  double k_l = 1e-2;       // linear spring stiffness, N/m
  double k_a = 1e-15;      // angular spring stiffness, N*m
  double k_c = 6e-4;       // collision stiffness, N/m
  double F_e = 100e-12;    // engine force per cell, N
  double v_b = 4e-6 / 60;  // gliding speed, m/s
  EngineKind engine = EngineKind::Distributed;

  double l0() const { return (L - W) / (N - 1); }
  double zeta_t() const { return (F_e / N) / v_b; }  // tangential drag, N*s/m
  double zeta_n() const { return 2.0 * zeta_t(); }   // normal drag, N*s/m
};

struct ReversalParams {
  bool enabled = true;
  double mean = 8.8 * 60;  // s
  double sd = 2.1 * 60;    // s
};

struct DomainParams {
  bool periodic = true;   // false: open plane
  double side = 100e-6;   // square side, m (periodic only)
};

struct SolverParams {
  std::string integrator = "dopri5";
  double atol = 2.5e-10;     // absolute tolerance on positions, m
  double max_step = 0.0;     // s; 0 means the thesis's W/(4 v_b)
  double initial_step = 1e-3;  // s
  double min_step = 1e-12;     // s; a step below this is a numerical failure
  // rosenbrock's Jacobian: "cells" differentiates the terms within cells only (contacts and
  // guiding explicit), "full" the whole right-hand side (docs/NUMERICS.md).
  std::string jacobian = "cells";
};

// Which chapter's rules: tangent definition and contact rules.
//   Chapter2: tangent along the average of adjacent springs; contacts as in 2.2 (with the
//             bending limiter when bending_limiter is set).
//   Chapter3: tangent towards the particle in front (Fig 3.2); contacts without the doubled
//             force at shared endpoints and without end-to-end friction (Fig 3.3); no limiter.
enum class Rules { Chapter2, Chapter3 };

// Where a contact force acts on two nearly parallel segments (docs/MODEL.md D20).
//   Thesis:   at the closest points (2.2), which jump from one end of the segments' overlap to
//             the other as a segment turns through parallel: the force is discontinuous there.
//   Interval: at the middle of the overlap when parallel, blended smoothly into the closest
//             points up to kParallelBlendAngle (segment.hpp): continuous, the thesis rule beyond.
enum class ParallelContacts { Thesis, Interval };

// Lateral restriction (thesis 3.2): particles outside the free leading tip get a normal drag
// ratio * zeta^t, unless the normal force on them exceeds F_c or an angular spring they belong
// to bends past alpha_c. Re-evaluated between accepted steps.
struct RestrictionParams {
  bool enabled = false;
  int free_tip = 3;             // N_f particles at the leading pole
  double drag_ratio = 1e6;      // restricted zeta^n / zeta^t
  double F_c = 200e-12;         // critical normal force, N
  double alpha_c = 0.7853981633974483;  // critical bend, rad (pi/4)
};

struct ModelParams {
  CellParams cell;
  ReversalParams reversal;
  DomainParams domain;
  SolverParams solver;
  bool contacts = true;         // segment-segment collisions between and within cells
  // Chapter 2 r_i / r_{i+2} limiter (ignored with Chapter 3 rules); its own switch (D25: a
  // scenario that does not set it gets contacts.enabled).
  bool bending_limiter = true;
  ParallelContacts parallel_contacts = ParallelContacts::Thesis;
  Rules rules = Rules::Chapter2;
  RestrictionParams restriction;
  // SI values of force-law keys that have no field above, by dotted key: cell.bending (B, J*m,
  // present only when the scenario gave it) and the keys of laws that keep their own parameters.
  // Each law's file reads its own entries (force_law.hpp).
  std::map<std::string, double> law_values;

  double max_step() const {
    return solver.max_step > 0 ? solver.max_step : cell.W / (4.0 * cell.v_b);
  }
};

}  // namespace myxo
