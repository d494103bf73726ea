#include "myxo/energy.hpp"
#include "myxo/segment.hpp"

#include <cmath>

namespace myxo {

double linear_spring_energy(const Population& pop, const Positions& r, double k_l, double l0, int first, int last) {
  const int N = pop.N;
  double e = 0;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 1 < N; ++i) {
      const int a = c * N + i;
      const double stretch = (r.row(a + 1) - r.row(a)).norm() - l0;
      e += 0.5 * k_l * stretch * stretch;
    }
  return e;
}

double angular_spring_energy(const Population& pop, const Positions& r, double k_a, int first, int last) {
  const int N = pop.N;
  double e = 0;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const Eigen::Vector2d l1 = r.row(a + 1) - r.row(a), l2 = r.row(a + 2) - r.row(a + 1);
      if (l1.squaredNorm() <= 0 || l2.squaredNorm() <= 0) continue;  // as AngularSpring: no force, no energy
      const double alpha = signed_angle(l1, l2);
      e += 0.5 * k_a * alpha * alpha;
    }
  return e;
}

double bending_limiter_energy(const Population& pop, const Positions& r, double k_c, double reach, int first,
                              int last) {
  const int N = pop.N;
  double e = 0;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const double len = (r.row(a) - r.row(a + 2)).norm();
      if (len >= reach || len <= 0) continue;  // as BendingLimiter
      e += 0.5 * k_c * (reach - len) * (reach - len);
    }
  return e;
}

}  // namespace myxo
