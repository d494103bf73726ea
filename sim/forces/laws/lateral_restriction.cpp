#include "myxo/laws/lateral_restriction.hpp"

#include <algorithm>
#include <cmath>

#include "myxo/segment.hpp"

namespace myxo {

namespace {
// The bend alpha_i (2D: |signed angle|; 3D: the unsigned angle, D27) and the normal force on a
// particle (2D: |n.F|; 3D: |F - (t.F) t|).
template <int D>
double bend(const Positions& r, int a) {
  const VecD<D> l1 = at<D>(r, a + 1) - at<D>(r, a), l2 = at<D>(r, a + 2) - at<D>(r, a + 1);
  if constexpr (D == 2)
    return std::abs(signed_angle(l1, l2));
  else
    return unsigned_angle(l1, l2);
}

template <int D>
double normal_force(const BodyAxes& axes, const Positions& F, int p) {
  if constexpr (D == 2) {
    return std::abs(at<D>(axes.n, p).dot(at<D>(F, p)));
  } else {
    const auto t = at<D>(axes.t, p);
    const auto f = at<D>(F, p);
    return (f - t.dot(f) * t).norm();
  }
}

template <int D>
bool update_flags(Population& pop, const Positions& F, const BodyAxes& axes, const RestrictionParams& par) {
  const int N = pop.N;
  if (pop.restricted.size() != static_cast<size_t>(pop.particles())) pop.restricted.assign(pop.particles(), 0);
  bool changed = false;
  std::vector<uint8_t> bent(N, 0);
  for (int c = 0; c < pop.cells(); ++c) {
    // Particles released by a bend past alpha_c: all three of each such angular spring.
    std::fill(bent.begin(), bent.end(), 0);
    for (int i = 0; i + 2 < N; ++i)
      if (bend<D>(pop.r, c * N + i) > par.alpha_c) bent[i] = bent[i + 1] = bent[i + 2] = 1;
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      const int from_lead = pop.ke[c] > 0 ? i : N - 1 - i;  // 0 at the leading pole
      const double fn = normal_force<D>(axes, F, p);
      const uint8_t r = from_lead >= par.free_tip && !bent[i] && !(fn > par.F_c);
      changed |= pop.restricted[p] != r;
      pop.restricted[p] = r;
    }
  }
  return changed;
}
}  // namespace

bool LateralRestriction::update(Population& pop, const Positions& F, const BodyAxes& axes) const {
  return with_dim(pop.r.cols(), [&](auto D) { return update_flags<D.value>(pop, F, axes, p_); });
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
