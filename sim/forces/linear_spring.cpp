#include <cmath>

#include "myxo/forces.hpp"

namespace myxo {

void LinearSpring::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 1 < N; ++i) {
      const int a = c * N + i;
      const Eigen::Vector2d l = ctx.r.row(a + 1) - ctx.r.row(a);
      const double len = l.norm();
      if (len <= 0) continue;  // coincident particles: no direction to pull along
      const Eigen::Vector2d f = (k_ * (len - l0_) / len) * l;  // on particle i, towards i+1 when stretched
      F.row(a) += f;
      F.row(a + 1) -= f;
    }
  }
}

}  // namespace myxo
