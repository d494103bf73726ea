#include "myxo/laws/substratum.hpp"

namespace myxo {

void Substratum::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  if (ctx.r.cols() != 3) return;  // a 2D population has no z (the law is not built for 2D scenes)
  const int N = ctx.pop.N;
  for (int p = first * N; p < last * N; ++p) {
    const double z = ctx.r(p, 2);
    if (z < half_w_) F(p, 2) += k_ * (half_w_ - z);  // -k^r (r_z - W/2) z-hat
  }
}

std::optional<double> Substratum::energy(const ForceContext& ctx, int first, int last) const {
  double e = 0;
  if (ctx.r.cols() != 3) return e;
  const int N = ctx.pop.N;
  for (int p = first * N; p < last * N; ++p) {
    const double depth = half_w_ - ctx.r(p, 2);
    if (depth > 0) e += 0.5 * k_ * depth * depth;
  }
  return e;
}

namespace {
struct Law final : ForceLaw {
  const char* name() const override { return "Substratum"; }
  std::vector<Key<ModelParams>> keys() const override {
    Key<ModelParams> dim;
    dim.path = dim_key::dim;
    dim.type = KeyType::Integer;
    dim.range = Range::between(2, 3);
    dim.thesis = "6.2";
    dim.doc = "dimension of the scene: 3 adds the substratum z = 0, the pseudo surface tension and the biofilm "
              "rule (Chapter 6); 2D initial configurations start on the substratum (z = W/2)";
    dim.get = [](const ModelParams& m) -> std::optional<KeyValue> { return KeyValue(static_cast<long long>(scene_dim(m))); };
    dim.set = [](ModelParams& m, const KeyValue& v) { m.law_values[dim_key::dim] = static_cast<double>(std::get<long long>(v)); };
    Key<ModelParams> kr = law_value_key(dim_key::substratum_stiffness, KeyType::Real, unit::N_per_m, Range::positive(), 0.0,
                                        "6.2", "substratum reaction stiffness k^r", "default: cell.k_contact (k^r = k^c)");
    kr.get = [](const ModelParams& m) -> std::optional<KeyValue> { return KeyValue(substratum_stiffness(m)); };
    return {dim, kr};
  }
  bool needed(const ModelParams& m) const override { return scene_dim(m) == 3; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<Substratum>(substratum_stiffness(m), m.cell.W);
  }
};
}  // namespace

const ForceLaw& substratum_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
