#pragma once
// The right-hand side of thesis Eq. 2.1: positions -> forces -> velocities.
// Holds the enabled force terms (a disabled term is not constructed and costs
// nothing) and the broad phase. Work is spread over OpenMP threads by blocks of
// whole cells; every cell's sum is computed in a fixed order, so the result is
// bit-identical for any thread count.
#include <memory>
#include <string>
#include <vector>

#include "myxo/energy.hpp"
#include "myxo/forces.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/params.hpp"

namespace myxo {

class Model {
 public:
  explicit Model(const ModelParams& params);

  // dr/dt at positions r (one row per particle), for the topology and engine directions of pop.
  void velocity(const Population& pop, const Positions& r, Positions& v);
  // Total force per particle at r (excluding drag).
  void forces(const Population& pop, const Positions& r, Positions& F);

  // Contact strain energy per segment (J), cells*(N-1) values; zeros without contacts.
  std::vector<double> segment_energy(const Population& pop, const Positions& r);

  // For the overdamped power balance (myxo/power_balance.hpp). The forces split into the engine
  // term F^e and the conservative terms F^c = -grad E (springs, angular springs, contacts,
  // bending limiter).
  // Engine forces alone at r (N).
  void engine_forces(const Population& pop, const Positions& r, Positions& F_engine);
  // Potential energy E of the conservative terms at r, by term (J).
  EnergyTerms potential_energy(const Population& pop, const Positions& r);
  // Powers at r with v the velocity at r (W): engine = sum F^e.v, dissipated = sum F.v with
  // F = F^e + F^c (>= 0: the drag is positive definite), conservative = sum F^c.v = -dE/dt.
  // Computed from the split forces, so `conservative` carries no cancellation of engine terms.
  struct Power {
    double engine = 0, dissipated = 0, conservative = 0;
  };
  Power power(const Population& pop, const Positions& r);

  // Name of the force term with the largest force on one cell at r, with that force: "Term (f pN)"
  // (for failure messages). The first term with a non-finite force on the cell wins: "Term
  // (non-finite pN)".
  std::string dominant_term(const Population& pop, const Positions& r, int cell);
  // A degenerate cell shape at r, where the force laws are not differentiable: a spring shorter
  // than l0/10 (its direction is undefined at zero length, and the angular forces' lever arm is
  // clamped there, D24) or two consecutive segments within 0.01 rad of pointing opposite ways
  // (the angular spring's force flips sign at alpha = +-pi). Never met at the thesis's strains.
  bool degenerate_geometry(const Population& pop, const Positions& r) const;
  // Tangents and normals of the last evaluation.
  const Frames& frames() const { return frames_; }

  const ModelParams& params() const { return p_; }
  std::vector<std::string> term_names() const;
  int evaluations() const { return evaluations_; }

 private:
  void prepare(const Population& pop, const Positions& r);
  void accumulate(const Population& pop, const Positions& r, int first, int last);

  ModelParams p_;
  std::vector<std::unique_ptr<ForceTerm>> terms_;
  AnisotropicDrag drag_;
  bool contacts_;
  // Owned by terms_; nullptr when the scene leaves the term out. potential_energy sums the
  // energies of the terms that are there.
  const LinearSpring* linear_ = nullptr;
  const AngularSpring* angular_ = nullptr;
  const SegmentContact* contact_ = nullptr;
  const BendingLimiter* limiter_ = nullptr;
  NeighbourGrid grid_;
  Frames frames_;
  Positions F_;
  Positions Fe_, Fc_, v_;  // power(): split forces and velocity
  int evaluations_ = 0;
};

}  // namespace myxo
