#include <cmath>

#include "myxo/forces.hpp"

namespace myxo {

namespace {
// Direction for a spring of zero length (coincident particles; docs/MODEL.md D21): the way its
// neighbouring springs point, else the cell's axis, else +x. Any fixed choice pushes the two
// particles apart with the full k^l l0; once apart, l_i/|l_i| takes over along the same line.
Eigen::Vector2d zero_length_direction(const Positions& r, int first, int N, int i) {
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  if (i > 0) u += r.row(first + i) - r.row(first + i - 1);
  if (i + 2 < N) u += r.row(first + i + 2) - r.row(first + i + 1);
  double n = u.norm();
  if (n > 0) return u / n;
  u = r.row(first + N - 1) - r.row(first);
  n = u.norm();
  return n > 0 ? Eigen::Vector2d(u / n) : Eigen::Vector2d(1, 0);
}
}  // namespace

void LinearSpring::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 1 < N; ++i) {
      const int a = c * N + i;
      const Eigen::Vector2d l = ctx.r.row(a + 1) - ctx.r.row(a);
      const double len = l.norm();
      Eigen::Vector2d f;
      if (len > 0) {
        f = (k_ * (len - l0_) / len) * l;  // on particle i, towards i+1 when stretched
      } else {  // coincident particles: no direction of their own (thesis silent)
        f = (-k_ * l0_) * zero_length_direction(ctx.r, c * N, N, i);
      }
      F.row(a) += f;
      F.row(a + 1) -= f;
    }
  }
}

}  // namespace myxo
