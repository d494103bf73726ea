#include "myxo/laws/surface_tension.hpp"

#include "myxo/laws/segment_contact.hpp"
#include "myxo/laws/substratum.hpp"

namespace myxo {

BiofilmRule biofilm_rule(const ModelParams& m) {
  BiofilmRule b;
  b.W = m.cell.W;
  b.d_e = law_value(m, surface_key::separation, surface_key::separation_default);
  b.box = m.domain.periodic ? m.domain.side : 0.0;
  b.gap = same_cell_gap(m.cell.W, m.cell.l0());
  return b;
}

void SurfaceTension::prepare(const ForceContext& ctx) {
  if (ctx.grid) {
    film_.compute(ctx.pop, ctx.r, *ctx.grid, in_);
  } else {
    NeighbourGrid grid;
    grid.build(ctx.pop, ctx.r, reach(), rule_.box);
    film_.compute(ctx.pop, ctx.r, grid, in_);
  }
  built_for_ = ctx.r.data();
  rows_ = ctx.r.rows();
}

const std::vector<uint8_t>& SurfaceTension::membership(const ForceContext& ctx, std::vector<uint8_t>& local) const {
  if (built_for_ == ctx.r.data() && rows_ == ctx.r.rows() && in_.size() == static_cast<size_t>(rows_)) return in_;
  NeighbourGrid grid;
  grid.build(ctx.pop, ctx.r, reach(), rule_.box);
  Biofilm film(rule_);
  film.compute(ctx.pop, ctx.r, grid, local);
  return local;
}

void SurfaceTension::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  if (ctx.r.cols() != 3) return;
  std::vector<uint8_t> local;
  const std::vector<uint8_t>& in = membership(ctx, local);
  const int N = ctx.pop.N;
  const double f = force_ / N;
  for (int p = first * N; p < last * N; ++p)
    if (!in[static_cast<size_t>(p)]) F(p, 2) -= f;
}

std::optional<double> SurfaceTension::energy(const ForceContext& ctx, int first, int last) const {
  double e = 0;
  if (ctx.r.cols() != 3) return e;
  std::vector<uint8_t> local;
  const std::vector<uint8_t>& in = membership(ctx, local);
  const int N = ctx.pop.N;
  for (int p = first * N; p < last * N; ++p)
    if (!in[static_cast<size_t>(p)]) e += force_ / N * ctx.r(p, 2);
  return e;
}

namespace {
struct Law final : ForceLaw {
  const char* name() const override { return "SurfaceTension"; }
  std::vector<Key<ModelParams>> keys() const override {
    namespace sk = surface_key;
    return {
        law_value_key(sk::enabled, KeyType::Boolean, unit::none, Range::any(), 1.0, "6.2",
                      "pseudo surface tension and biofilm rule (model.dim = 3 only)"),
        law_value_key(sk::scale, KeyType::Real, unit::none, Range::at_least(0), sk::scale_default, "6.2",
                      "surface tension scale k^s: F^s = -k^s (F^e/N) z-hat on particles outside the biofilm",
                      "dimensionless"),
        law_value_key(sk::separation, KeyType::Real, unit::um, Range::at_least(0), sk::separation_default, "6.2",
                      "biofilm contact separation d_e: substratum contact r_z < W/2 + d_e, particle contact d < W + d_e"),
    };
  }
  bool needed(const ModelParams& m) const override {
    return scene_dim(m) == 3 && law_value(m, surface_key::enabled, 1.0) != 0;
  }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<SurfaceTension>(law_value(m, surface_key::scale, surface_key::scale_default), m.cell.F_e,
                                            biofilm_rule(m));
  }
};
}  // namespace

const ForceLaw& surface_tension_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
