#pragma once
// Reversal events (thesis 2.2): after each accepted step a cell reverses
// (k^e -> -k^e) when t - t_LR > T_R; then a new T_R is drawn from a normal
// distribution, redrawing non-positive values.
#include "myxo/params.hpp"
#include "myxo/population.hpp"
#include "myxo/rng.hpp"

namespace myxo {

class Reversals {
 public:
  explicit Reversals(const ReversalParams& p) : p_(p) {}
  // Sets T_R and t_LR for every cell at the start of a run (time t0). Phases are
  // spread: t_LR = t0 - u T_R with u uniform in [0, 1) (docs/MODEL.md).
  void initialise(Population& pop, double t0, Rng& rng) const;
  // Applies due reversals at time t; returns how many cells reversed.
  int apply(Population& pop, double t, Rng& rng) const;
  double draw(Rng& rng) const;  // one reversal interval, s (> 0)

 private:
  ReversalParams p_;
};

}  // namespace myxo
