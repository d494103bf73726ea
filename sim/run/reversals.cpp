#include "myxo/reversals.hpp"

#include <limits>

namespace myxo {

double Reversals::draw(Rng& rng) const {
  if (!p_.enabled) return std::numeric_limits<double>::infinity();
  for (;;) {
    const double T = rng.normal(p_.mean, p_.sd);
    if (T > 0) return T;
  }
}

void Reversals::initialise(Population& pop, double t0, Rng& rng) const {
  for (int c = 0; c < pop.cells(); ++c) {
    pop.T_R[c] = draw(rng);
    pop.t_last_reversal[c] = p_.enabled ? t0 - rng.uniform() * pop.T_R[c] : t0;
  }
}

int Reversals::apply(Population& pop, double t, Rng& rng) const {
  if (!p_.enabled) return 0;
  int n = 0;
  for (int c = 0; c < pop.cells(); ++c) {
    if (t - pop.t_last_reversal[c] > pop.T_R[c]) {
      pop.ke[c] = -pop.ke[c];
      pop.t_last_reversal[c] = t;
      pop.T_R[c] = draw(rng);
      ++n;
    }
  }
  return n;
}

}  // namespace myxo
