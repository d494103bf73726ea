#pragma once
#include "myxo/integrator.hpp"

namespace myxo {

class Dopri5 final : public Integrator {
 public:
  Dopri5(double atol, double max_step, double initial_step, double min_step);
  std::string name() const override { return "dopri5"; }
  double step(OdeSystem& sys, double& t, Positions& y, double h_max) override;
  void reset() override { fsal_valid_ = false; }

 private:
  double atol_, max_step_, min_step_;
  bool fsal_valid_ = false;
  Positions k1_, k2_, k3_, k4_, k5_, k6_, k7_, ytmp_, ynew_;
};

}  // namespace myxo
