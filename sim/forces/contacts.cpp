#include <cmath>
#include <cstdlib>

#include "myxo/forces.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/segment.hpp"

namespace myxo {

// Each cell gathers the contact forces on its own segment ends, so a pair is
// evaluated once from each side. The pair is always solved in a canonical
// order (lower segment id first) so both sides see bit-identical geometry and
// the forces are exactly opposite.
template <class Fn>
void SegmentContact::for_each_contact(const ForceContext& ctx, int c, Fn&& fn) const {
  const int N = ctx.pop.N, spc = N - 1;
  const double W2 = W_ * W_;
  for (int i = 0; i < spc; ++i) {
    const int s = c * spc + i;
    const int ps = c * N + i;
    ctx.grid->for_each_candidate(s, [&](int q) {
      const int cq = q / spc, j = q % spc;
      if (q == s || (cq == c && std::abs(i - j) < 2)) return;  // adjacent segments share an end
      const int pq = cq * N + j;
      const bool s_first = s < q;
      const int p1 = s_first ? ps : pq, p2 = s_first ? pq : ps;
      const Eigen::Vector2d a1 = ctx.r.row(p1), b1 = ctx.r.row(p1 + 1);
      const Eigen::Vector2d shift = periodic_shift(a1, ctx.r.row(p2).transpose(), box_);
      const Eigen::Vector2d a2 = ctx.r.row(p2).transpose() + shift, b2 = ctx.r.row(p2 + 1).transpose() + shift;
      const ClosestPoints cp = closest_points(a1, b1, a2, b2);
      if (cp.dist2 >= W2) return;
      fn(s, ps, s_first, cp, a1, b1);
    });
  }
}

void SegmentContact::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  for (int c = first; c < last; ++c) {
    for_each_contact(ctx, c, [&](int, int ps, bool s_first, const ClosestPoints& cp, const Eigen::Vector2d& a1,
                                 const Eigen::Vector2d& b1) {
      const double d = std::sqrt(cp.dist2);
      Eigen::Vector2d dir;
      if (d > 1e-6 * W_) {
        dir = cp.d / d;
      } else {  // coincident: push along the normal of the first segment
        const Eigen::Vector2d u = b1 - a1;
        const double lu = u.norm();
        dir = lu > 0 ? Eigen::Vector2d(-u.y() / lu, u.x() / lu) : Eigen::Vector2d(1, 0);
      }
      const Eigen::Vector2d f = (k_ * (W_ - d)) * dir;  // on segment 1, away from segment 2
      if (s_first) {
        F.row(ps) += (1 - cp.s) * f;
        F.row(ps + 1) += cp.s * f;
      } else {
        F.row(ps) -= (1 - cp.t) * f;
        F.row(ps + 1) -= cp.t * f;
      }
    });
  }
}

void SegmentContact::segment_energy(const ForceContext& ctx, int first, int last, std::vector<double>& out) const {
  for (int c = first; c < last; ++c) {
    for_each_contact(ctx, c, [&](int s, int, bool, const ClosestPoints& cp, const Eigen::Vector2d&,
                                 const Eigen::Vector2d&) {
      const double overlap = W_ - std::sqrt(cp.dist2);
      out[s] += 0.25 * k_ * overlap * overlap;  // half of (1/2) k^c (W - d)^2
    });
  }
}

}  // namespace myxo
