#include "myxo/laws/bending_limiter.hpp"

namespace myxo {

namespace {
template <int D>
void add_limits(const ForceContext& ctx, int first, int last, double k, double reach, Positions& F) {
  const int N = ctx.pop.N;
  for (int c = first; c < last; ++c) {
    for (int i = 0; i + 2 < N; ++i) {
      const int a = c * N + i;
      const VecD<D> d = at<D>(ctx.r, a) - at<D>(ctx.r, a + 2);
      const double len = d.norm();
      if (len >= reach || len <= 0) continue;
      const VecD<D> f = (-k * (len - reach) / len) * d;  // pushes r_i away from r_{i+2}
      at<D>(F, a) += f;
      at<D>(F, a + 2) -= f;
    }
  }
}

}  // namespace

void BendingLimiter::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  with_dim(ctx.r.cols(), [&](auto D) { add_limits<D.value>(ctx, first, last, k_, reach_, F); });
}

std::optional<double> BendingLimiter::energy(const ForceContext& ctx, int first, int last) const {
  return with_dim(ctx.r.cols(), [&](auto D) {
    return sum_over_pairs<D.value>(ctx, first, last, 2, [&](double len) {
      return len >= reach_ || len <= 0 ? 0.0 : 0.5 * k_ * (reach_ - len) * (reach_ - len);  // as add()
    });
  });
}

double limiter_reach(double W, double l0) { return l0 < W * (1 - 1e-9) ? l0 : W; }

namespace {
constexpr const char* kKey = "contacts.bending_limiter";

struct Law final : ForceLaw {
  const char* name() const override { return "BendingLimiter"; }
  std::vector<Key<ModelParams>> keys() const override {
    Key<ModelParams> k = bool_key<ModelParams>(kKey, [](ModelParams& m) -> bool& { return m.bending_limiter; },
                                               "2.2", "the Chapter 2 limiter of r_i, r_{i+2} (not with model.rules = chapter3)");
    k.note = "default: contacts.enabled (docs/MODEL.md D25)";
    return {k};
  }
  void convert(ModelParams& m, const std::set<std::string>& given) const override {
    if (!given.count(kKey)) m.bending_limiter = m.contacts;  // D25
  }
  bool needed(const ModelParams& m) const override {
    return m.bending_limiter && m.rules == Rules::Chapter2 && m.cell.N >= 3;
  }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<BendingLimiter>(m.cell.k_c, limiter_reach(m.cell.W, m.cell.l0()));
  }
};
}  // namespace

const ForceLaw& bending_limiter_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
