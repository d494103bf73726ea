#include <cmath>

#include "myxo/laws/linear_spring.hpp"

namespace myxo {

namespace {
// A spring of zero length (coincident particles; docs/MODEL.md D21) pushes its particles apart
// with the full k^l l0 along the way its neighbouring springs point, else the cell's axis, else
// +x: once apart, l_i/|l_i| takes over along the same line. In a second pass, only when there is one:
// the loop over the springs that have a length stays as it was.
template <int D>
[[gnu::noinline, gnu::cold]] void push_zero_length(const Positions& r, int first, int N, int i, double k_l0,
                                                   Positions& F) {
  using V = VecD<D>;
  V u = V::Zero();
  if (i > 0) u += at<D>(r, first + i) - at<D>(r, first + i - 1);
  if (i + 2 < N) u += at<D>(r, first + i + 2) - at<D>(r, first + i + 1);
  double n = u.norm();
  if (!(n > 0)) {
    u = at<D>(r, first + N - 1) - at<D>(r, first);
    n = u.norm();
  }
  const V dir = n > 0 ? V(u / n) : V(V::UnitX());
  at<D>(F, first + i) -= k_l0 * dir;
  at<D>(F, first + i + 1) += k_l0 * dir;
}

template <int D>
void add_springs(const ForceContext& ctx, int first, int last, double k, double l0, Positions& F) {
  using V = VecD<D>;
  const int N = ctx.pop.N;
  bool zero = false;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 1 < N; ++i) {
      const int a = c * N + i;
      const V l = at<D>(ctx.r, a + 1) - at<D>(ctx.r, a);
      const double len = l.norm();
      if (__builtin_expect(len <= 0, 0)) {  // coincident particles: no direction of their own (thesis silent)
        zero = true;
        continue;
      }
      const V f = (k * (len - l0) / len) * l;  // on particle i, towards i+1 when stretched
      at<D>(F, a) += f;
      at<D>(F, a + 1) -= f;
    }
  }
  if (!zero) return;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 1 < N; ++i)
      if (!((at<D>(ctx.r, c * N + i + 1) - at<D>(ctx.r, c * N + i)).norm() > 0))
        push_zero_length<D>(ctx.r, c * N, N, i, k * l0, F);
}

}  // namespace

void LinearSpring::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  with_dim(ctx.r.cols(), [&](auto D) { add_springs<D.value>(ctx, first, last, k_, l0_, F); });
}

std::optional<double> LinearSpring::energy(const ForceContext& ctx, int first, int last) const {
  return with_dim(ctx.r.cols(), [&](auto D) {
    return sum_over_pairs<D.value>(ctx, first, last, 1, [&](double len) {
      const double stretch = len - l0_;
      return 0.5 * k_ * stretch * stretch;
    });
  });
}

namespace {
struct Law final : ForceLaw {
  const char* name() const override { return "LinearSpring"; }
  std::vector<Key<ModelParams>> keys() const override {
    return {real_key<ModelParams>("cell.k_linear", unit::N_per_m, Range::positive(),
                                  [](ModelParams& m) -> double& { return m.cell.k_l; }, "Table 2.1",
                                  "linear spring stiffness k^l")};
  }
  bool needed(const ModelParams&) const override { return true; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<LinearSpring>(m.cell.k_l, m.cell.l0());
  }
};
}  // namespace

const ForceLaw& linear_spring_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
