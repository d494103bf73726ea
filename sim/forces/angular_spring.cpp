#include <algorithm>
#include <cmath>

#include "myxo/forces.hpp"
#include "myxo/segment.hpp"

namespace myxo {

// In 2D the torque direction m_i = l_i x l_{i+1} is +-z; with the signed angle
// alpha_i = atan2(l_i x l_{i+1}, l_i . l_{i+1}) the thesis's forces become
//   F_i = k^a alpha_i (l_i,y, -l_i,x) / l_i^2,  F_{i+2} = k^a alpha_i (l_{i+1},y, -l_{i+1},x) / l_{i+1}^2,
//   F_{i+1} = -(F_i + F_{i+2}),
// which is minus the gradient of (1/2) k^a alpha_i^2: linear and angular momentum are conserved.
void AngularSpring::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const Eigen::Vector2d l1 = ctx.r.row(a + 1) - ctx.r.row(a);
      const Eigen::Vector2d l2 = ctx.r.row(a + 2) - ctx.r.row(a + 1);
      const double n1 = l1.squaredNorm(), n2 = l2.squaredNorm();
      if (n1 <= 0 || n2 <= 0) continue;
      const double alpha = signed_angle(l1, l2);
      const double tau = k_ * alpha;
      // The lever arm is at least l_min: a spring just leaving zero length would otherwise
      // turn a finite torque into an unbounded force (D24). l_min = l0/10: never met at the
      // thesis's strains (a few %), so the force is the energy's gradient there.
      const Eigen::Vector2d fi = (tau / std::max(n1, l_min2_)) * Eigen::Vector2d(l1.y(), -l1.x());
      const Eigen::Vector2d fk = (tau / std::max(n2, l_min2_)) * Eigen::Vector2d(l2.y(), -l2.x());
      F.row(a) += fi;
      F.row(a + 2) += fk;
      F.row(a + 1) -= fi + fk;
    }
  }
}

}  // namespace myxo
