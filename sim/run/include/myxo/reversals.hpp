#pragma once
// Reversal events (thesis 2.2): after each accepted step a cell reverses
// (k^e -> -k^e) when t - t_LR > T_R; then a new T_R is drawn from a normal
// distribution, redrawing non-positive values. With reversal suppression (thesis 5.3,
// docs/MODEL.md D30) a cell whose head is in a head-to-tail interaction does not reverse, and its
// clock restarts: t_LR = t at every accepted step it is held, so it reverses T_R after release.
#include <functional>
#include <vector>

#include "myxo/params.hpp"
#include "myxo/population.hpp"
#include "myxo/rng.hpp"

namespace myxo {

// Which cells' heads are held in a head-to-tail interaction at pop.r: out[c] != 0 (pop.cells()
// entries). The guiding geometry reports it (myxo/laws/guiding.hpp, HeadEngagement); the
// reversal events never see forces.
using HeldHeads = std::function<void(const Population& pop, std::vector<char>& out)>;

class Reversals {
 public:
  explicit Reversals(const ReversalParams& p, HeldHeads held = {}) : p_(p), held_(std::move(held)) {}
  // From a scene: with reversal.suppression the heads held by the guiding geometry of its
  // guiding.* keys (whether or not a guiding force is on: Movies 5.36-5.39).
  explicit Reversals(const ModelParams& m);
  // Sets T_R and t_LR for every cell at the start of a run (time t0). Phases are
  // spread: t_LR = t0 - u T_R with u uniform in [0, 1) (docs/MODEL.md).
  void initialise(Population& pop, double t0, Rng& rng) const;
  // Applies due reversals at time t; returns how many cells reversed. Restarts the clock of every
  // held cell (suppression).
  int apply(Population& pop, double t, Rng& rng) const;
  double draw(Rng& rng) const;  // one reversal interval, s (> 0)
  bool suppression() const { return static_cast<bool>(held_); }

 private:
  ReversalParams p_;
  HeldHeads held_;
  mutable std::vector<char> held_now_;
};

}  // namespace myxo
