#pragma once
// The step-size controller of both integrators (Dopri5, Rosenbrock): absolute error control,
// max norm over coordinates of the embedded error estimate <= atol (m), and Hairer's
// controller (Solving ODEs I, II.4): next step h * 0.9 (1/err)^(1/order), growth at most 5x
// (none right after a rejection), shrink at most 5x, at most max_step. A step whose error
// estimate or new state is not finite is never accepted and is retried at h/10. Error control
// may not push h below min_step: then the step fails with IntegrationError, naming the row
// behind the last rejected attempt (Integrator::failed_row()).
//
// Use, for one accepted step:
//   double h = ctl.first_attempt(h_proposal, h_max);
//   for (;;) {
//     ctl.check_floor(h, h_max, t, failed_row);  // throws once error control gives up
//     ... err, y_new of a step h ...
//     if (ctl.judge(err, y_new)) { h_proposal = ctl.accept(h, stats); break; }
//     h = ctl.reject(h, stats);
//   }
#include <string>

#include "myxo/integrator.hpp"

namespace myxo {

class StepController {
 public:
  // method: named in the failure message ("Dormand-Prince"). order: the local error estimate of
  // a step h is ~ h^order (5 for Dormand-Prince's 4th-order embedded solution, 3 for
  // ROS34PW2's 2nd-order one), i.e. the error exponent is 1/order. predictive: after an accepted
  // step, also Gustafsson's prediction from the last accepted step's error, and the smaller wins
  // (Rosenbrock: it ends the accept/reject alternation at a steady error; docs/NUMERICS.md).
  StepController(std::string method, double atol, double max_step, double min_step, int order,
                 bool predictive = false);

  double atol() const { return atol_; }
  double max_step() const { return max_step_; }
  // Largest scaled error estimate (err/atol) of any accepted step: always finite and <= 1.
  double max_accepted_error() const { return max_accepted_err_; }

  // The first attempt of a step: the proposal, at most max_step and h_max (the caller's limit,
  // e.g. the time left to the end).
  double first_attempt(double proposal, double h_max);
  // Before every attempt: throws IntegrationError when h is below the floor by error control
  // (an attempt clipped to h_max may be shorter), with failed_row set as described above
  // (-1 when this step made no attempt).
  void check_floor(double h, double h_max, double t, int& failed_row) const;
  // Judges an attempt by its error estimate and new state (same shape; kept by reference
  // until the next attempt for the failure report): true when it is accepted.
  bool judge(const Positions& err, const Positions& y_new);
  // The last judged attempt's scaled error estimate (err/atol; may be non-finite), and
  // whether it and the new state were finite.
  double error() const { return err_; }
  bool finite() const { return finite_; }
  // After judge() accepted an attempt of step h: counts it, returns the next step's proposal.
  double accept(double h, StepStats& stats);
  // After judge() rejected an attempt of step h: counts it, returns the step to retry with.
  double reject(double h, StepStats& stats);

 private:
  std::string method_;
  double atol_, max_step_, min_step_;
  double exponent_;  // -1/order
  bool predictive_;
  double h_acc_ = 0, err_acc_ = 1;  // the last accepted step and its error (predictive)
  double max_accepted_err_ = 0;
  // The attempt being judged, in the current step.
  double err_ = 0;
  bool finite_ = true, rejected_ = false;
  const Positions *rejected_err_ = nullptr, *rejected_y_ = nullptr;
};

}  // namespace myxo
