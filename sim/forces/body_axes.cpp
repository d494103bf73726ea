#include <cmath>

#include <Eigen/Geometry>

#include "myxo/body_axes.hpp"

namespace myxo {

namespace {
template <int D>
void body_axes(const Population& pop, const Positions& r, int first, int last, BodyAxes& out, Rules rules) {
  using V = VecD<D>;
  const bool front = rules == Rules::Chapter3;
  const int N = pop.N;
  for (int c = first; c < last; ++c) {
    const double ke = pop.ke[c];
    for (int i = 0; i < N; ++i) {
      const int p = c * N + i;
      V dir = V::Zero();
      // Chapter 3 interior particles use only the spring towards the particle in front.
      const bool use_prev = i > 0 && !(front && i + 1 < N && ke < 0);
      const bool use_next = i + 1 < N && !(front && i > 0 && ke > 0);
      if (use_prev) dir += at<D>(r, p) - at<D>(r, p - 1);  // l_{i-1}
      if (use_next) dir += at<D>(r, p + 1) - at<D>(r, p);  // l_i
      dir *= -ke;
      const double len = dir.norm();
      // A zero-length tangent (a folded cell) has no direction: fall back to the cell axis.
      if (len <= 0) {
        dir = -ke * (at<D>(r, c * N + N - 1) - at<D>(r, c * N));
        const double l2 = dir.norm();
        dir = l2 > 0 ? V(dir / l2) : V(V::UnitX());
      } else {
        dir /= len;
      }
      at<D>(out.t, p) = dir;
      if constexpr (D == 2) {
        at<D>(out.n, p) = Eigen::Vector2d(-dir.y(), dir.x());
      } else {
        // n = z x t normalised, horizontal; x x t for a vertical t. b = t x n.
        Eigen::Vector3d n(-dir.y(), dir.x(), 0.0);
        double ln = n.norm();
        if (!(ln > 1e-12)) {
          n = Eigen::Vector3d::UnitX().cross(dir);
          ln = n.norm();
        }
        n /= ln;
        at<D>(out.n, p) = n;
        at<D>(out.b, p) = dir.cross(n);
      }
    }
  }
}
}  // namespace

void compute_body_axes(const Population& pop, const Positions& r, int first, int last, BodyAxes& out,
                       Rules rules) {
  const auto rows = r.rows(), d = r.cols();
  // Sized by the caller for the whole population (threads share out); here only if it is not.
  if (out.t.rows() != rows || out.t.cols() != d) {
    out.t.resize(rows, d);
    out.n.resize(rows, d);
    if (d == 3) out.b.resize(rows, d); else out.b.resize(0, d);
  }
  with_dim(d, [&](auto D) { body_axes<D.value>(pop, r, first, last, out, rules); });
}

}  // namespace myxo
