#pragma once
#include "myxo/integrator.hpp"
#include "myxo/step_controller.hpp"

namespace myxo {

class Dopri5 final : public Integrator {
 public:
  Dopri5(double atol, double max_step, double initial_step, double min_step);
  std::string name() const override { return "dopri5"; }
  double step(OdeSystem& sys, double& t, Positions& y, double h_max) override;
  void reset() override { fsal_valid_ = false; }

  // Stiffness detection as in Hairer's DOPRI5: after every accepted step h|lambda|
  // is estimated from k7, k6 and the two points they were evaluated at; 15
  // consecutive accepted steps with h|lambda| > 3.25 (the stability boundary)
  // mean the step is limited by stability, not accuracy. Sticky once set;
  // 6 non-stiff steps in a row reset the count.
  bool stiff_detected() const { return stiff_detected_; }
  double last_h_lambda() const { return last_h_lambda_; }
  std::string advice() const override;
  // Largest scaled error estimate (err/atol) of any accepted step: always finite and <= 1
  // (as Rosenbrock::max_accepted_error).
  double max_accepted_error() const { return ctl_.max_accepted_error(); }

 private:
  StepController ctl_;  // order 5: the embedded solution is of order 4
  bool fsal_valid_ = false;
  void detect_stiffness(double h_lambda, double t);
  int stiff_count_ = 0, nonstiff_ = 0;
  bool stiff_detected_ = false;
  double stiff_time_ = 0, last_h_lambda_ = 0;
  Positions k1_, k2_, k3_, k4_, k5_, k6_, k7_, ytmp_, ynew_;
};

}  // namespace myxo
