#include "myxo/laws/lateral_restriction.hpp"

#include <cmath>

#include "myxo/segment.hpp"

namespace myxo {

bool LateralRestriction::update(Population& pop, const Positions& F, const BodyAxes& axes) const {
  const int N = pop.N;
  if (pop.restricted.size() != static_cast<size_t>(pop.particles())) pop.restricted.assign(pop.particles(), 0);
  bool changed = false;
  std::vector<uint8_t> bent(N, 0);
  for (int c = 0; c < pop.cells(); ++c) {
    // Particles released by a bend past alpha_c: all three of each such angular spring.
    std::fill(bent.begin(), bent.end(), 0);
    for (int i = 0; i + 2 < N; ++i) {
      const Eigen::Vector2d l1 = pop.r.row(c * N + i + 1) - pop.r.row(c * N + i);
      const Eigen::Vector2d l2 = pop.r.row(c * N + i + 2) - pop.r.row(c * N + i + 1);
      const double alpha = std::abs(signed_angle(l1, l2));
      if (alpha > p_.alpha_c) bent[i] = bent[i + 1] = bent[i + 2] = 1;
    }
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      const int from_lead = pop.ke[c] > 0 ? i : N - 1 - i;  // 0 at the leading pole
      const double fn = std::abs(axes.n.row(p).dot(F.row(p)));
      const uint8_t r = from_lead >= p_.free_tip && !bent[i] && !(fn > p_.F_c);
      changed |= pop.restricted[p] != r;
      pop.restricted[p] = r;
    }
  }
  return changed;
}

namespace {
struct Law final : ForceLaw {
  const char* name() const override { return "LateralRestriction"; }
  std::vector<Key<ModelParams>> keys() const override {
    using M = ModelParams;
    return {
        bool_key<M>("restriction.enabled", [](M& m) -> bool& { return m.restriction.enabled; }, "3.2",
                    "lateral restriction of the cell body"),
        int_key<M>("restriction.free_tip", Range::between(0, 100), [](M& m) -> int& { return m.restriction.free_tip; },
                   "3.2", "free particles N_f at the leading pole", "at most cell.particles"),
        real_key<M>("restriction.critical_force", unit::pN, Range::positive(),
                    [](M& m) -> double& { return m.restriction.F_c; }, "3.2", "critical normal force F_c"),
        real_key<M>("restriction.drag_ratio", unit::none, Range::at_least(1),
                    [](M& m) -> double& { return m.restriction.drag_ratio; }, "3.2",
                    "restricted zeta^n / zeta^t (choice: the thesis gives none, docs/MODEL.md)"),
        real_key<M>("restriction.critical_angle", unit::degree, Range{0, 180, true, false},
                    [](M& m) -> double& { return m.restriction.alpha_c; }, "3.2", "critical bend alpha_c"),
    };
  }
  void convert(ModelParams& m, const std::set<std::string>&) const override {
    // Unused without restriction: an N = 2 rod without it needs no free_tip.
    if (m.restriction.enabled && m.restriction.free_tip > m.cell.N)
      throw KeyError("restriction.free_tip", std::to_string(m.restriction.free_tip) + " is out of range");
  }
  bool needed(const ModelParams& m) const override { return m.restriction.enabled; }
  std::unique_ptr<ForceTerm> make(const ModelParams&) const override { return nullptr; }  // mobility only
};
}  // namespace

const ForceLaw& lateral_restriction_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
