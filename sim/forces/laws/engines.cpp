#include "myxo/laws/engines.hpp"

namespace myxo {

void DistributedEngine::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  const double f = F_ / N;
  with_dim(F.cols(), [&](auto D) {
    if (const std::vector<uint8_t>* in = ctx.biofilm) {  // 3D: none on particles outside the biofilm (6.2)
      for (int p = first * N; p < last * N; ++p)
        if ((*in)[static_cast<size_t>(p)]) at<D.value>(F, p) += f * at<D.value>(ctx.axes.t, p);
      return;
    }
    for (int p = first * N; p < last * N; ++p) at<D.value>(F, p) += f * at<D.value>(ctx.axes.t, p);
  });
}

void RearEngine::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  with_dim(F.cols(), [&](auto D) {
    for (int c = first; c < last; ++c) {
      const int p = ctx.pop.row(c, ctx.pop.trail(c));
      if (ctx.biofilm && !(*ctx.biofilm)[static_cast<size_t>(p)]) continue;  // outside the biofilm (6.2)
      at<D.value>(F, p) += F_ * at<D.value>(ctx.axes.t, p);
    }
  });
}

namespace {
template <class Term, EngineKind kKind>
struct EngineLaw final : ForceLaw {
  explicit EngineLaw(const char* name) : name_(name) {}
  const char* name() const override { return name_; }
  bool needed(const ModelParams& m) const override { return m.cell.engine == kKind; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override { return std::make_unique<Term>(m.cell.F_e); }
  const char* name_;
};
}  // namespace

const ForceLaw& distributed_engine_law() {
  static const EngineLaw<DistributedEngine, EngineKind::Distributed> law("DistributedEngine");
  return law;
}

const ForceLaw& rear_engine_law() {
  static const EngineLaw<RearEngine, EngineKind::Rear> law("RearEngine");
  return law;
}

}  // namespace myxo
