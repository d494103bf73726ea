#include "myxo/laws/head_tail_adhesion.hpp"

#include <cmath>

#include "myxo/neighbour_grid.hpp"
#include "myxo/segment.hpp"

namespace myxo {

namespace {
// Segment index (within its cell) of the head and the tail: the segments at the leading and the
// trailing pole. For k^e = 1 particle 0 leads: head segment 0, tail segment N-2.
int head_segment(const Population& pop, int c) { return pop.ke[c] > 0 ? 0 : pop.N - 2; }
int tail_segment(const Population& pop, int c) { return pop.ke[c] > 0 ? pop.N - 2 : 0; }
}  // namespace

template <int D>
VecD<D> HeadTailAdhesion::pair_force(const Positions& r, int h, int t, double& s, double& u) const {
  const VecD<D> a1 = at<D>(r, h), b1 = at<D>(r, h + 1);
  const VecD<D> shift = periodic_shift<D>(a1, at<D>(r, t), box_);
  const VecD<D> a2 = at<D>(r, t) + shift, b2 = at<D>(r, t + 1) + shift;
  const ClosestPointsD<D> cp = closest_points<D>(a1, b1, a2, b2);
  s = cp.s;
  u = cp.t;
  const double d = std::sqrt(cp.dist2);
  if (!(d > W_ && d < W_ + d_g_)) return VecD<D>::Zero();
  return (-k_ * (d - W_) / d) * cp.d;  // cp.d points from the tail to the head: pull the head back
}

void HeadTailAdhesion::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  with_dim(ctx.r.cols(), [&](auto D) { add_forces<D.value>(ctx, first, last, F); });
}

template <int D>
void HeadTailAdhesion::add_forces(const ForceContext& ctx, int first, int last, Positions& F) const {
  const Population& pop = ctx.pop;
  const int N = pop.N, spc = N - 1;
  for (int c = first; c < last; ++c) {
    // Both roles of cell c, each pair solved as (head, tail) so both cells see the same numbers.
    const int hs = head_segment(pop, c), ts = tail_segment(pop, c);
    ctx.grid->for_each_candidate(c * spc + hs, [&](int q) {  // c's head near another's tail
      const int cq = q / spc, j = q % spc;
      if (j != tail_segment(pop, cq) || (cq == c && j == hs)) return;
      double s, u;
      const VecD<D> f = pair_force<D>(ctx.r, c * N + hs, cq * N + j, s, u);
      at<D>(F, c * N + hs) += (1 - s) * f;
      at<D>(F, c * N + hs + 1) += s * f;
    });
    ctx.grid->for_each_candidate(c * spc + ts, [&](int q) {  // c's tail near another's head
      const int cq = q / spc, j = q % spc;
      if (j != head_segment(pop, cq) || (cq == c && j == ts)) return;
      double s, u;
      const VecD<D> f = pair_force<D>(ctx.r, cq * N + j, c * N + ts, s, u);
      at<D>(F, c * N + ts) -= (1 - u) * f;
      at<D>(F, c * N + ts + 1) -= u * f;
    });
  }
}

namespace {
constexpr const char* kOn = "guiding.head_tail_adhesion";
constexpr const char* kMax = "guiding.max_force";
constexpr const char* kDist = "guiding.distance";
constexpr double kMaxDefault = 200e-12;  // thesis 5.2: 200 pN unless a movie says 100 or 1000
constexpr double kDistDefault = 0.25e-6;  // thesis 5.2 "2.5 um (i.e. half of ... W)": W/2, D28

struct Law final : ForceLaw {
  const char* name() const override { return "HeadTailAdhesion"; }
  std::vector<Key<ModelParams>> keys() const override {
    return {
        law_value_key(kOn, KeyType::Boolean, unit::none, Range::any(), 0.0, "5.2 (case a)",
                      "head-to-tail adhesion between the head of one cell and the tail of another"),
        law_value_key(kMax, KeyType::Real, unit::pN, Range::positive(), kMaxDefault, "5.2",
                      "largest guiding force F^g_max, reached at the gap guiding.distance"),
        law_value_key(kDist, KeyType::Real, unit::um, Range::positive(), kDistDefault, "5.2 (D28)",
                      "guiding distance d_g: the gap d - W between the segments' surfaces"),
    };
  }
  bool needed(const ModelParams& m) const override { return law_value(m, kOn, 0.0) != 0 && m.cell.N >= 2; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<HeadTailAdhesion>(law_value(m, kMax, kMaxDefault), law_value(m, kDist, kDistDefault),
                                              m.cell.W, m.domain.periodic ? m.domain.side : 0.0);
  }
};
}  // namespace

const ForceLaw& head_tail_adhesion_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
