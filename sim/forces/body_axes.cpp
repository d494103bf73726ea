#include <cmath>

#include "myxo/body_axes.hpp"

namespace myxo {

void compute_body_axes(const Population& pop, const Positions& r, int first, int last, BodyAxes& out,
                       Rules rules) {
  const bool front = rules == Rules::Chapter3;
  const int N = pop.N;
  for (int c = first; c < last; ++c) {
    const double ke = pop.ke[c];
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      Eigen::Vector2d dir = Eigen::Vector2d::Zero();
      // Chapter 3 interior particles use only the spring towards the particle in front.
      const bool use_prev = i > 0 && !(front && i + 1 < N && ke < 0);
      const bool use_next = i + 1 < N && !(front && i > 0 && ke > 0);
      if (use_prev) dir += r.row(p) - r.row(p - 1);       // l_{i-1}
      if (use_next) dir += r.row(p + 1) - r.row(p);       // l_i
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

}  // namespace myxo
