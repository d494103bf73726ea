#pragma once
// Integrators behind one interface. The state is one row per particle (m);
// the system gives dr/dt. An integrator takes one accepted step at a time so
// that events (reversals) can run between steps, as thesis 2.2 asks.
#include <memory>
#include <stdexcept>
#include <string>

#include "myxo/params.hpp"
#include "myxo/population.hpp"

namespace myxo {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void rhs(double t, const Positions& y, Positions& dydt) = 0;
  // Rows per independent block (one cell's particles): the Jacobian is nearly
  // block diagonal with blocks of block_rows() rows (x and y of each row).
  // 0: no structure known.
  virtual int block_rows() const { return 0; }
  // The part of dydt that couples rows within a block only (no coupling between blocks), for a
  // block-diagonal Jacobian: perturbing one coordinate of every block at once then leaks nothing
  // from one block into another. False (dydt untouched) when the system has no such split.
  virtual bool block_rhs(const Positions& /*y*/, Positions& /*dydt*/) { return false; }
  // How many rows apart within a block block_rhs() reads y: its rows i depend on rows j with
  // |i - j| <= R only, so rows more than 2 R apart share no Jacobian row and their columns can
  // be differenced together. -1: not known (any row of the block).
  virtual int block_reach() const { return -1; }
  // Adds to the block-diagonal Jacobian J of block_rhs (block_rows() D rows, one block after the
  // other in its columns) an approximation of what couples blocks, on each block's own rows and
  // columns (the myxo model: the contacts' stiffness, docs/MODEL.md D74). False (J untouched)
  // when the system has none.
  virtual bool add_block_coupling(const Positions& /*y*/, Eigen::MatrixXd& /*J*/) { return false; }
  // out = Q U, what couples the blocks and the last add_block_coupling() left out of them (the
  // whole Jacobian is J + Q), for iterating on the stage systems (block Jacobi).
  virtual void block_residual(const Positions& U, Positions& out) { out.setZero(U.rows(), U.cols()); }
  // True where y lies on or next to a point at which rhs is not differentiable because the
  // geometry is degenerate (the myxo model: a spring shorter than l0/10, a bend within 0.01 rad
  // of pi): there a Jacobian describes one side of a jump, and the stiff integrator steps
  // explicitly instead (docs/NUMERICS.md). Ordinary states answer false.
  virtual bool degenerate(const Positions& /*y*/) const { return false; }
};

struct StepStats {
  long accepted = 0, rejected = 0, rhs_evaluations = 0;
  long explicit_steps = 0;  // of the accepted: taken explicitly by rosenbrock in degenerate states
};

// Thrown when the integrator cannot continue (step below the floor, non-finite state).
class IntegrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // One accepted step from (t, y) of at most h_max; advances t and y and returns the step taken.
  virtual double step(OdeSystem& sys, double& t, Positions& y, double h_max) = 0;
  // Forget cached derivatives: call after the system changed discontinuously (an event).
  virtual void reset() = 0;
  // A hint for the user about the choice of integrator (e.g. "the problem is stiff:
  // the stiff integrator would be faster"); empty when there is nothing to say.
  virtual std::string advice() const { return ""; }
  // After step() threw IntegrationError: the state row (particle) behind the last rejected
  // attempt of that step, i.e. the first row with a non-finite error estimate or new state, else
  // the row with the largest error estimate. -1 when that step made no attempt (its first
  // step size was already below the floor).
  int failed_row() const { return failed_row_; }

  double next_step() const { return h_; }
  void set_next_step(double h) { h_ = h; }
  const StepStats& stats() const { return stats_; }

 protected:
  double h_ = 1e-3;
  StepStats stats_;
  int failed_row_ = -1;
};

// "dopri5": Dormand-Prince 5(4); "rosenbrock": ROS34PW2 Rosenbrock-W (stiff,
// rosenbrock.hpp). Both: absolute error control (max norm over coordinates <= atol)
// and the thesis's maximum step, by one StepController (step_controller.hpp).
// Throws std::invalid_argument for an unknown name.
std::unique_ptr<Integrator> make_integrator(const SolverParams& solver, double max_step);

}  // namespace myxo
