#pragma once
// The right-hand side of thesis Eq. 2.1, the equation of motion of every particle i:
//
//   dr_i/dt = M_i F_i,   F_i = sum over the scene's force terms of F_i^term(r)
//
//   F^term  LinearSpring        k^l (|l| - l0) l/|l| along each spring          laws/linear_spring
//           AngularSpring       k^a alpha torques on each bend                  laws/angular_spring
//           DistributedEngine   F^e/N t_i on every particle         (or)        laws/engines
//           RearEngine          F^e t on the trailing particle                  laws/engines
//           SegmentContact      k^c (W - d) between touching segments           laws/segment_contact
//           BendingLimiter      k^c (reach - d) between r_i and r_{i+2}         laws/bending_limiter
//   M_i     AnisotropicDrag     t t^T / zeta^t + n n^T / zeta^n                 anisotropic_drag
//           (LateralRestriction: zeta^n -> drag_ratio zeta^t on restricted particles, set
//            between steps from F; laws/lateral_restriction)
//   t_i, n_i                    body axes (Chapter 2 or 3 tangent)              body_axes
//
// The terms are the registered force laws (force_law.hpp, laws.def) whose leave-out rule says the
// scene needs them, in registration order: a term the scene does not need is not constructed and
// costs nothing, and the broad phase (NeighbourGrid) is built only when a term reads it. Work is
// spread over OpenMP threads by blocks of whole cells; every cell's sum is computed in a fixed
// order, so the result is bit-identical for any thread count.
#include <memory>
#include <string>
#include <vector>

#include "myxo/anisotropic_drag.hpp"
#include "myxo/cell_stiffness.hpp"
#include "myxo/energy.hpp"
#include "myxo/force_law.hpp"
#include "myxo/neighbour_list.hpp"
#include "myxo/params.hpp"

namespace myxo {

class Model {
 public:
  explicit Model(const ModelParams& params);

  // dr/dt at positions r (one row per particle), for the topology and engine directions of pop.
  void velocity(const Population& pop, const Positions& r, Positions& v);
  // dr/dt from the terms that act within cells only (every term that does not read the broad
  // phase: springs, engines, the bending limiter, the substratum): what the stiff integrator's
  // per-cell Jacobian is taken of, where perturbing one coordinate of every cell at once is
  // exact. 3D: the biofilm membership (which decides which particles have an engine) is the one
  // of the last velocity() evaluation, held fixed: it is piecewise constant in the positions, so
  // the derivative is the true one away from its switches (Rosenbrock takes its Jacobian at the
  // state of its last velocity() call, except on a retry after a non-finite estimate, where any
  // approximation serves a W-method). False (v untouched) if no membership has been computed yet.
  bool cell_velocity(const Population& pop, const Positions& r, Positions& v);
  // How far along a cell cell_velocity()'s velocity of particle i reads positions: the largest
  // ForceTerm::chain_reach() of the terms within cells, at least 1 (the drag's body axes at i
  // read i - 1 and i + 1); -1 if some term does not state its reach.
  int cell_reach() const { return cell_reach_; }
  // Adds to the block-diagonal velocity Jacobian J ((D N) x (D N cells), CellStiffness's layout)
  // the terms' stiffness between cells on each cell's own particles, times the mobility at r
  // (docs/MODEL.md D74): the part of dr/dt's derivative that cell_velocity() leaves out, as far
  // as the terms give it. False (J untouched) when no term has one. Evaluates the broad phase.
  // It keeps the pairs between cells whose coupling the blocks leave out (CellStiffness).
  bool add_cell_stiffness(const Population& pop, const Positions& r, Eigen::MatrixXd& J);
  // out = Q U, the coupling between cells that the last add_cell_stiffness() left out of J's
  // blocks (J_true = J_blocks + Q), with the mobility of that state: zero rows where no pair acts.
  void contact_residual(const Population& pop, const Positions& U, Positions& out) const;
  // Total force per particle at r (excluding drag).
  void forces(const Population& pop, const Positions& r, Positions& F);

  // Contact strain energy per segment (J), cells*(N-1) values; zeros without contacts.
  std::vector<double> segment_energy(const Population& pop, const Positions& r);

  // For the overdamped power balance (myxo/power_balance.hpp). The forces split into the engine
  // terms F^e (ForceTerm::engine) and the conservative terms F^c = -grad E.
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
  // From the next velocity() on, keep a copy of the positions and engine directions each is
  // evaluated at (one copy per evaluation), so that last_forces() can return its forces.
  void remember_evaluations() { remember_ = true; }
  // If the last evaluation was velocity() at exactly r (bit for bit) with pop's engine directions
  // and remember_evaluations() was on: F = its total forces (axes() are its axes), true. Else
  // false and F untouched. Exact, so reusing it changes nothing (the lateral restriction's forces
  // at an accepted state: dopri5's last stage is there).
  bool last_forces(const Population& pop, const Positions& r, Positions& F) const;
  // Tangents and normals of the last evaluation.
  const BodyAxes& axes() const { return axes_; }

  const ModelParams& params() const { return p_; }
  std::vector<std::string> term_names() const;
  int evaluations() const { return evaluations_; }
  // The shared broad phase (D73): built for the terms that read ctx.grid, at their largest reach.
  const NeighbourList& neighbour_list() const { return list_; }

 private:
  void size_buffers(const Positions& r);  // F_ and axes_ shaped as r
  void prepare(const Population& pop, const Positions& r);
  // F_ and axes_ of cells [first, last) at r; within_cells: only the terms that do not read the
  // broad phase (cell_velocity).
  void accumulate(const Population& pop, const Positions& r, int first, int last, bool within_cells = false);
  // v = the drag's mobility times F_ for every cell, block by block (over threads).
  void drift(const Population& pop, const Positions& r, Positions& v, bool within_cells);
  ForceContext context(const Population& pop, const Positions& r) const {
    return {pop, r, axes_, grid_needed_ ? &list_.grid() : nullptr, biofilm_term_ ? biofilm_term_->biofilm() : nullptr,
            grid_needed_ ? &list_ : nullptr};
  }

  ModelParams p_;
  std::vector<std::unique_ptr<ForceTerm>> terms_;
  AnisotropicDrag drag_;
  const ForceTerm* biofilm_term_ = nullptr;  // the term that computes the biofilm (3D scenes)
  bool grid_needed_ = false;  // some term reads the broad phase
  double grid_reach_ = 0;     // the largest reach of the terms that read it (m)
  bool pairs_needed_ = false; // some term reads the list's candidate pairs
  int pair_gap_ = 0;          // the least pair_gap() of those terms (0: none yet)
  int cell_reach_ = 1;        // cell_reach()
  NeighbourList list_;        // the broad phase, kept across evaluations (D73)
  std::vector<std::vector<PairCoupling>> couplings_;  // add_cell_stiffness()'s, per block of cells
  std::vector<const ForceTerm*> between_cells_;  // the terms that read the broad phase (add_cell_stiffness)
  BodyAxes axes_;
  Positions F_;
  Positions Fe_, Fc_, v_;  // power(): split forces and velocity
  int evaluations_ = 0;
  bool remember_ = false, last_valid_ = false;  // last_: velocity()'s state, if remember_
  Positions last_r_;
  std::vector<int> last_ke_;
};

}  // namespace myxo
