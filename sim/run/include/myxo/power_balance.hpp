#pragma once
// The overdamped power balance, a residual that needs no reference trajectory.
//
// With engine forces F^e, conservative forces F^c = -grad E (linear and angular springs,
// contacts, bending limiter; E their potential energy) and the velocity v = D^-1 (F^e + F^c)
// of Eq. 2.1 (contacts: the thesis rule; contacts.parallel = "interval" is not conservative near
// parallel, docs/MODEL.md D20), every exact solution satisfies
//   P_engine - P_dissipated = dE/dt,  P_engine = sum F^e.v,  P_dissipated = sum (F^e + F^c).v,
// since dE/dt = grad E . v = -sum F^c.v. The residual of a run is
//   R = integral (P_engine - P_dissipated) dt - (E(T) - E(0)),
// reported relative to integral P_dissipated dt. A reversal (or a change of lateral restriction)
// switches the velocity field but not E: the integrand jumps there, so the integral is taken
// piecewise between such events (E is continuous across them).
//
// The integrand -sum F^c.v is sampled at both ends of every accepted step (Simulation's step
// hook) with the dynamics the step was taken with, and integrated per piece by composite
// cubic-interpolation quadrature on the non-uniform step grid (4th order; see integrate()). The
// same integral with the trapezoidal rule is kept as a check: their difference estimates the
// quadrature error where the integrand is smooth between step ends (not at jumps between them;
// docs/NUMERICS.md).
#include <cmath>
#include <vector>

#include "myxo/model.hpp"
#include "myxo/params.hpp"
#include "myxo/simulation.hpp"

namespace myxo {

struct PowerBalanceResult {
  double engine_work = 0;        // integral P_engine dt, J
  double dissipated = 0;         // integral P_dissipated dt, J
  double balance = 0;            // integral (P_engine - P_dissipated) dt = -integral sum F^c.v dt, J
  double balance_trapezoid = 0;  // the same with the trapezoidal rule, J
  double energy_start = 0, energy_end = 0;  // E at the first and last step, J
  double t_start = 0, t_end = 0;            // s
  long nodes = 0, pieces = 0;               // quadrature nodes (step ends), event-free pieces

  double residual() const { return balance - (energy_end - energy_start); }  // R, J
  double relative() const { return residual() / dissipated; }                // R / integral P_diss
  // |R(cubic) - R(trapezoid)| / integral P_diss: an estimate of the quadrature's share.
  double quadrature_relative() const { return std::abs(balance - balance_trapezoid) / dissipated; }
};

class PowerBalance {
 public:
  // Owns its own Model (the simulation's is not disturbed).
  explicit PowerBalance(const ModelParams& params);
  // Feed every accepted step: sim.set_step_hook([&](const StepView& s) { pb.on_step(s); }).
  void on_step(const StepView& s);
  // The balance up to the last step fed (the open piece included). Throws std::logic_error if no
  // step was fed.
  PowerBalanceResult result();

  // Integral over [t.front(), t.back()] of samples f at increasing times t: on each interval the
  // cubic through four neighbouring nodes (shifted inwards at the ends), integrated exactly by
  // 2-point Gauss-Legendre; the quadratic through all nodes for 3 nodes, the trapezoid for 2.
  // An interval whose 4-node stencil has spacings differing by more than 1000x (a step clipped
  // at an output time) falls back to the trapezoid (interpolation there is ill-conditioned).
  static double integrate(const std::vector<double>& t, const std::vector<double>& f);
  static double integrate_trapezoid(const std::vector<double>& t, const std::vector<double>& f);

 private:
  struct Sample {
    double engine, dissipated, balance;  // P_engine, P_dissipated, -sum F^c.v (W)
  };
  Sample sample(const Population& pop, const Positions& r);
  void add_open_piece(PowerBalanceResult& r) const;  // the open piece's integrals added to r
  void close_piece();

  Model model_;
  std::vector<double> t_;                 // nodes of the open piece
  std::vector<double> pe_, pd_, pb_;      // integrands at the nodes
  PowerBalanceResult closed_;             // sums over the closed pieces
  bool started_ = false;
  Population last_;                       // state after the last step (for E at the end)
};

}  // namespace myxo
