#include "myxo/forces.hpp"

namespace myxo {

void DistributedEngine::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  const int N = ctx.pop.N;
  const double f = F_ / N;
  for (int p = first * N; p < last * N; ++p) F.row(p) += f * ctx.frames.t.row(p);
}

void RearEngine::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  for (int c = first; c < last; ++c) {
    const int p = ctx.pop.row(c, ctx.pop.trail(c));
    F.row(p) += F_ * ctx.frames.t.row(p);
  }
}

}  // namespace myxo
