#pragma once
// "rosenbrock": ROS34PW2, a 4-stage, order-3, L-stable, stiffly accurate
// Rosenbrock-W method with an embedded order-2 solution (Rang & Angermann,
// BIT Numer. Math. 45 (2005) 761-787; coefficients as in PETSc TSROSWRA34PW2).
// Being a W-method it keeps order 3 with any Jacobian approximation, so the
// Jacobian is only an approximation and is reused over several steps.
//
// Jacobian: block diagonal with one 2n x 2n block per OdeSystem::block_rows()
// = n rows (one cell), by coloured two-sided differences: coordinate k of every
// block is perturbed at once. With block_jacobian they differentiate
// OdeSystem::block_rhs, the terms within cells (exact under the colouring; not
// counted in stats().rhs_evaluations; rows more than 2 OdeSystem::block_reach() apart perturbed
// together, the same Jacobian in half the evaluations), and the contacts are explicit, unless block_coupling
// adds OdeSystem::add_block_coupling (each contact's stiffness on its own cells, D74);
// otherwise the whole rhs (two counted evaluations per block coordinate), into whose blocks
// the contacts leak. Stage systems
// (I/(h gamma) - J_c) u = r are solved cell by cell with a dense LU (BlockLU).
//
// Error control as Dopri5, by the same StepController (step_controller.hpp) with the
// exponent 1/3 of the order-2 embedded solution: max norm over coordinates of
// (y - y_embedded) <= atol (absolute, m), step at most max_step. A step with a
// non-finite error estimate or state is never accepted. The system is treated as
// autonomous (the time argument is passed to rhs but df/dt is neglected): true for
// the myxo model.
//
// Degenerate states (OdeSystem::degenerate: a zero-length spring, a bend of pi) are
// stepped with the embedded Dormand-Prince instead, with the same tolerance and step
// limits, until the state leaves them: the force is not differentiable there, and a
// Jacobian of one side of the jump kept a collapsed cell collapsed and stretched a
// hairpin's spring by 27% (docs/NUMERICS.md). Those steps count in stats().
#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "myxo/block_lu.hpp"
#include "myxo/dopri5.hpp"
#include "myxo/integrator.hpp"
#include "myxo/step_controller.hpp"

namespace myxo {

class Rosenbrock final : public Integrator {
 public:
  // jacobian_max_age: accepted steps a Jacobian may be reused for (>= 1; 10 measured
  // best in wall time on 500-cell populations, see docs/NUMERICS.md). A step rejected
  // with a non-finite estimate on a Jacobian that is not fresh recomputes it before the
  // retry; finite rejections keep it.
  // block_jacobian: differentiate OdeSystem::block_rhs (the within-block part) where the system
  // has one, else (or when false) the whole rhs.
  static constexpr int kJacobianMaxAge = 10;
  static constexpr int kCouplingSweeps = 2;
  // block_coupling (with block_jacobian): add OdeSystem::add_block_coupling to each block (the
  // contacts' stiffness on their own cells, "contacts" in the scenario).
  Rosenbrock(double atol, double max_step, double initial_step, double min_step, int jacobian_max_age = kJacobianMaxAge,
             bool block_jacobian = false, bool block_coupling = false);
  std::string name() const override { return "rosenbrock"; }
  double step(OdeSystem& sys, double& t, Positions& y, double h_max) override;
  // The Jacobian is kept (a W-method needs only an approximation): events change
  // the model's derivative only weakly (an engine reversal flips a 2e-5 N/m term).
  // The explicit steps' cached derivative is dropped.
  void reset() override { explicit_.reset(); }
  // Discards the Jacobian: the next step recomputes it.
  void invalidate_jacobian() { jac_age_ = -1; }

  long jacobian_evaluations() const { return jac_evals_; }
  long factorizations() const { return factorizations_; }
  // Largest scaled error estimate (err/atol) of any accepted step, explicit ones included:
  // always finite and <= 1.
  double max_accepted_error() const { return std::max(ctl_.max_accepted_error(), explicit_.max_accepted_error()); }
  // Accepted steps taken explicitly because the state was degenerate.
  long explicit_steps() const { return stats_.explicit_steps; }

 private:
  void compute_jacobian(OdeSystem& sys, double t, const Positions& y);
  void factorize(double h);
  // u = the stage system's solution for right-hand side u: the blocks' LU, then, when the
  // Jacobian has the system's block coupling, kCouplingSweeps block-Jacobi sweeps on its residual.
  void solve_stage(OdeSystem& sys, Positions& u);
  double explicit_step(OdeSystem& sys, double& t, Positions& y, double h_max);

  StepController ctl_;  // order 3: the embedded solution is of order 2
  int jac_max_age_;
  int jac_age_ = -1;      // accepted steps since the Jacobian was computed; -1: none
  double h_factored_ = 0; // step the LU factors belong to (0: none)
  long jac_evals_ = 0, factorizations_ = 0;
  Dopri5 explicit_;       // for degenerate states
  bool was_explicit_ = false;

  int nb_ = 0;       // block size (coordinates)
  int blocks_ = 0;
  Eigen::MatrixXd J_;  // nb x (nb * blocks): block c in columns [c*nb, (c+1)*nb)
  BlockLU lu_;         // (I/(h gamma) - J_c) per block, at h_factored_
  Positions f0_, ytmp_, ftmp_, fback_, ynew_, err_;
  Positions fcell_;  // the within-block rhs at y (block_rhs), when the system has one
  bool block_jacobian_ = false, block_coupling_ = false;
  bool coupled_ = false;       // the Jacobian holds the system's block coupling (add_block_coupling)
  Positions rstage_, qstage_;  // solve_stage's right-hand side and residual
  Positions u_[4];
};

}  // namespace myxo
