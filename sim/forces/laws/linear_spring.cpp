#include <cmath>

#include "myxo/laws/linear_spring.hpp"

namespace myxo {

namespace {
// A spring of zero length (coincident particles; docs/MODEL.md D21) pushes its particles apart
// with the full k^l l0 along the way its neighbouring springs point, else the cell's axis, else
// +x: once apart, l_i/|l_i| takes over along the same line. In a second pass, only when there is one:
// the loop over the springs that have a length stays as it was.
[[gnu::noinline, gnu::cold]] void push_zero_length(const Positions& r, int first, int N, int i, double k_l0,
                                                   Positions& F) {
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  if (i > 0) u += r.row(first + i) - r.row(first + i - 1);
  if (i + 2 < N) u += r.row(first + i + 2) - r.row(first + i + 1);
  double n = u.norm();
  if (!(n > 0)) {
    u = r.row(first + N - 1) - r.row(first);
    n = u.norm();
  }
  const Eigen::Vector2d dir = n > 0 ? Eigen::Vector2d(u / n) : Eigen::Vector2d(1, 0);
  F.row(first + i) -= k_l0 * dir;
  F.row(first + i + 1) += k_l0 * dir;
}
}  // namespace

void LinearSpring::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  bool zero = false;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 1 < N; ++i) {
      const int a = c * N + i;
      const Eigen::Vector2d l = ctx.r.row(a + 1) - ctx.r.row(a);
      const double len = l.norm();
      if (__builtin_expect(len <= 0, 0)) {  // coincident particles: no direction of their own (thesis silent)
        zero = true;
        continue;
      }
      const Eigen::Vector2d f = (k_ * (len - l0_) / len) * l;  // on particle i, towards i+1 when stretched
      F.row(a) += f;
      F.row(a + 1) -= f;
    }
  }
  if (!zero) return;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 1 < N; ++i)
      if (!((ctx.r.row(c * N + i + 1) - ctx.r.row(c * N + i)).norm() > 0))
        push_zero_length(ctx.r, c * N, N, i, k_ * l0_, F);
}

std::optional<double> LinearSpring::energy(const ForceContext& ctx, int first, int last) const {
  const int N = ctx.pop.N;
  double e = 0;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + 1 < N; ++i) {
      const int a = c * N + i;
      const double stretch = (ctx.r.row(a + 1) - ctx.r.row(a)).norm() - l0_;
      e += 0.5 * k_ * stretch * stretch;
    }
  return e;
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
