#include <algorithm>
#include <cmath>

#include "myxo/calibration.hpp"
#include "myxo/laws/angular_spring.hpp"
#include "myxo/segment.hpp"

namespace myxo {

// In 2D the torque direction m_i = l_i x l_{i+1} is +-z; with the signed angle
// alpha_i = atan2(l_i x l_{i+1}, l_i . l_{i+1}) the thesis's forces become
//   F_i = k^a alpha_i (l_i,y, -l_i,x) / l_i^2,  F_{i+2} = k^a alpha_i (l_{i+1},y, -l_{i+1},x) / l_{i+1}^2,
//   F_{i+1} = -(F_i + F_{i+2}),
// which is minus the gradient of (1/2) k^a alpha_i^2: linear and angular momentum are conserved.
// In 3D (thesis 6.2, D27) alpha_i = atan2(|m_i|, l_i . l_{i+1}) >= 0 and the same forces are
//   F_i = -k^a alpha_i (m_i x l_i) / (|m_i| l_i^2),  F_{i+2} = -k^a alpha_i (m_i x l_{i+1}) / (|m_i| l_{i+1}^2):
// |l| times the unit vector perpendicular to l in the bending plane that straightens the bend,
// again minus the gradient of (1/2) k^a alpha_i^2 (the 2D formula is its m = +-|m| z case).
namespace {
template <int D>
void add_bends(const ForceContext& ctx, int first, int last, double k, double l_min2, Positions& F) {
  using V = VecD<D>;
  const int N = ctx.pop.N;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const V l1 = at<D>(ctx.r, a + 1) - at<D>(ctx.r, a);
      const V l2 = at<D>(ctx.r, a + 2) - at<D>(ctx.r, a + 1);
      const double n1 = l1.squaredNorm(), n2 = l2.squaredNorm();
      if (n1 <= 0 || n2 <= 0) continue;
      V fi, fk;
      // The lever arm is at least l_min: a spring just leaving zero length would otherwise
      // turn a finite torque into an unbounded force (D24). l_min = l0/10: never met at the
      // thesis's strains (a few %), so the force is the energy's gradient there.
      if constexpr (D == 2) {
        const double alpha = signed_angle(l1, l2);
        const double tau = k * alpha;
        fi = (tau / std::max(n1, l_min2)) * Eigen::Vector2d(l1.y(), -l1.x());
        fk = (tau / std::max(n2, l_min2)) * Eigen::Vector2d(l2.y(), -l2.x());
      } else {
        const Eigen::Vector3d m = l1.cross(l2);
        const double lm = m.norm();
        if (!(lm > 0)) continue;  // straight (or folded back): no bending plane, no force
        const double tau = k * bend_atan2(lm, l1.dot(l2)) / lm;
        fi = (-tau / std::max(n1, l_min2)) * m.cross(l1);
        fk = (-tau / std::max(n2, l_min2)) * m.cross(l2);
      }
      at<D>(F, a) += fi;
      at<D>(F, a + 2) += fk;
      at<D>(F, a + 1) -= fi + fk;
    }
  }
}

template <int D>
double bend_energy(const ForceContext& ctx, int first, int last, double k) {
  using V = VecD<D>;
  const int N = ctx.pop.N;
  double e = 0;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const V l1 = at<D>(ctx.r, a + 1) - at<D>(ctx.r, a), l2 = at<D>(ctx.r, a + 2) - at<D>(ctx.r, a + 1);
      if (l1.squaredNorm() <= 0 || l2.squaredNorm() <= 0) continue;  // as add(): no force, no energy
      double alpha;
      if constexpr (D == 2)
        alpha = signed_angle(l1, l2);
      else
        alpha = unsigned_angle(l1, l2);
      e += 0.5 * k * alpha * alpha;
    }
  return e;
}
}  // namespace

void AngularSpring::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  with_dim(ctx.r.cols(), [&](auto D) { add_bends<D.value>(ctx, first, last, k_, l_min2_, F); });
}

std::optional<double> AngularSpring::energy(const ForceContext& ctx, int first, int last) const {
  return with_dim(ctx.r.cols(), [&](auto D) { return bend_energy<D.value>(ctx, first, last, k_); });
}

namespace {
constexpr const char* kBending = "cell.bending";

struct Law final : ForceLaw {
  const char* name() const override { return "AngularSpring"; }
  std::vector<Key<ModelParams>> keys() const override {
    Key<ModelParams> B = real_key<ModelParams>(
        kBending, unit::J_m, Range::positive(), [](ModelParams& m) -> double& { return m.law_values[kBending]; },
        "2.2, Fig 2.6", "bending stiffness B; converted to k^a by the cantilever of thesis 2.2",
        "exactly one of cell.bending, cell.k_angular");
    B.get = [](const ModelParams& m) -> std::optional<KeyValue> {  // input only: absent unless given
      const auto it = m.law_values.find(kBending);
      if (it == m.law_values.end()) return std::nullopt;
      return KeyValue(it->second);
    };
    B.excludes = "cell.k_angular";
    Key<ModelParams> ka = real_key<ModelParams>(
        "cell.k_angular", unit::N_m, Range::positive(), [](ModelParams& m) -> double& { return m.cell.k_a; },
        "Table 2.1", "angular spring stiffness k^a", "exactly one of cell.bending, cell.k_angular");
    ka.excludes = kBending;
    return {B, ka};
  }
  void convert(ModelParams& m, const std::set<std::string>& given) const override {
    if (!given.count(kBending)) return;
    if (m.cell.N < 3) throw KeyError(kBending, "needs cell.particles >= 3 (a cell of 2 particles cannot bend)");
    m.cell.k_a = angular_stiffness_for_bending(m.cell, m.law_values.at(kBending));
  }
  bool needed(const ModelParams& m) const override { return m.cell.N >= 3 && m.cell.k_a > 0; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<AngularSpring>(m.cell.k_a, 0.1 * m.cell.l0());
  }
};
}  // namespace

const ForceLaw& angular_spring_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
