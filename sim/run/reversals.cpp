#include "myxo/reversals.hpp"

#include <limits>
#include <memory>

#include "myxo/laws/guiding.hpp"

namespace myxo {

Reversals::Reversals(const ModelParams& m) : p_(m.reversal) {
  if (!m.reversal.enabled || law_value(m, reversal_suppression_key, 0.0) == 0 || m.cell.N < 2) return;
  auto engagement = std::make_shared<HeadEngagement>(GuidingGeometry::from(m));
  held_ = [engagement](const Population& pop, std::vector<char>& out) { engagement->engaged(pop, out); };
}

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
  if (held_) held_(pop, held_now_);
  int n = 0;
  for (int c = 0; c < pop.cells(); ++c) {
    if (held_ && held_now_[static_cast<size_t>(c)]) {
      pop.t_last_reversal[c] = t;  // suppressed: the clock restarts while the head is held (D30)
      continue;
    }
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
