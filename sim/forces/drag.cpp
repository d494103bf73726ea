#include <cmath>

#include "myxo/forces.hpp"

namespace myxo {

void compute_frames(const Population& pop, const Positions& r, int first, int last, Frames& out) {
  const int N = pop.N;
  for (int c = first; c < last; ++c) {
    const double ke = pop.ke[c];
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      Eigen::Vector2d dir = Eigen::Vector2d::Zero();
      if (i > 0) dir += r.row(p) - r.row(p - 1);       // l_{i-1}
      if (i + 1 < N) dir += r.row(p + 1) - r.row(p);   // l_i
      dir *= -ke;
      const double len = dir.norm();
      // A zero-length tangent (a folded cell) has no direction: fall back to the cell axis.
      if (len <= 0) {
        dir = -ke * (r.row(c * N + N - 1) - r.row(c * N)).transpose();
        const double l2 = dir.norm();
        dir = l2 > 0 ? Eigen::Vector2d(dir / l2) : Eigen::Vector2d(1, 0);
      } else {
        dir /= len;
      }
      out.t.row(p) = dir;
      out.n.row(p) = Eigen::Vector2d(-dir.y(), dir.x());
    }
  }
}

void AnisotropicDrag::velocity(const Frames& fr, const Positions& F, int row_first, int row_last,
                               Positions& v) const {
  for (int p = row_first; p < row_last; ++p) {
    const double ft = fr.t.row(p).dot(F.row(p)), fn = fr.n.row(p).dot(F.row(p));
    v.row(p) = (ft * inv_t_) * fr.t.row(p) + (fn * inv_n_) * fr.n.row(p);
  }
}

}  // namespace myxo
