#include "myxo/forces.hpp"

namespace myxo {

void BendingLimiter::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const Eigen::Vector2d d = ctx.r.row(a) - ctx.r.row(a + 2);
      const double len = d.norm();
      if (len >= reach_ || len <= 0) continue;
      const Eigen::Vector2d f = (-k_ * (len - reach_) / len) * d;  // pushes r_i away from r_{i+2}
      F.row(a) += f;
      F.row(a + 2) -= f;
    }
  }
}

}  // namespace myxo
