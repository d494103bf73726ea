// The geometry of short-range guiding (thesis 5.2) shared by its three cases and by reversal
// suppression: one head/tail segment pair search, the force of a pair, and which heads are engaged.
#include "myxo/laws/guiding.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "myxo/segment.hpp"

namespace myxo {

namespace {

// The pair of head segment row h (of a cell with direction ke_h) and tail segment row t (ke_t).
// The head pole is the head segment's P = 0 end for k^e = +1 (particle 0) and its P = 1 end for
// k^e = -1; the tail pole the opposite ends. closest_points clamps to exactly 0 or 1, so the
// pole tests are exact.
template <int D>
HeadTailPair<D> solve(const Positions& r, int h, int t, int ke_h, int ke_t, double box) {
  const VecD<D> a1 = at<D>(r, h), b1 = at<D>(r, h + 1);
  const VecD<D> shift = periodic_shift<D>(a1, at<D>(r, t), box);
  const VecD<D> a2 = at<D>(r, t) + shift, b2 = at<D>(r, t + 1) + shift;
  const ClosestPointsD<D> cp = closest_points<D>(a1, b1, a2, b2);
  return {h, t, cp.s, cp.t, std::sqrt(cp.dist2), cp.d, cp.s == (ke_h > 0 ? 0.0 : 1.0), cp.t == (ke_t > 0 ? 1.0 : 0.0)};
}

enum class Role { Head, Tail };

template <int D>
bool guides(PairRule rule, const HeadTailPair<D>& p) {
  switch (rule) {
    case PairRule::Segments: return true;
    case PairRule::Poles: return p.head_pole && p.tail_pole;
    case PairRule::HeadPole: return p.head_pole;
  }
  return true;
}

// The one head/tail pair search. Role::Head: fn(pair) for every tail segment (of any cell, c's own
// included, not the head segment itself) among the grid's candidates of c's head segment;
// Role::Tail: for every head segment near c's tail segment. Each pair is solved as (head, tail)
// whichever side asks, so both cells see the same numbers. fn tests d itself. The partners come
// in ascending segment id, whatever the broad phase's order (a Verlet list kept from an earlier
// state lists them differently), so the forces' sums do not depend on it (D73). Only the pairs
// g.pairs lets guide are passed on (D78).
template <int D, class Fn>
void for_each_partner(const Population& pop, const Positions& r, const NeighbourGrid& grid, const GuidingGeometry& g,
                      int c, Role role, Fn&& fn) {
  const int N = pop.N, spc = N - 1;
  const bool head = role == Role::Head;
  const int mine = head ? head_segment(pop, c) : tail_segment(pop, c);
  thread_local std::vector<int> found;
  found.clear();
  grid.for_each_candidate<D>(c * spc + mine, [&](int q) {
    const int cq = q / spc, j = q % spc;
    if (j != (head ? tail_segment(pop, cq) : head_segment(pop, cq)) || (cq == c && j == mine)) return;
    found.push_back(q);
  });
  std::sort(found.begin(), found.end());
  for (const int q : found) {
    const int own = c * N + mine, other = pop.segment_row(q), ko = pop.ke[q / spc];
    const HeadTailPair<D> p = head ? solve<D>(r, own, other, pop.ke[c], ko, g.box)
                                   : solve<D>(r, other, own, ko, pop.ke[c], g.box);
    if (guides(g.pairs, p)) fn(p);
  }
}

}  // namespace

GuidingGeometry GuidingGeometry::from(const ModelParams& m) {
  const double F_max = law_value(m, guiding_key::max_force, guiding_key::max_force_default);
  const double d_g = law_value(m, guiding_key::distance, guiding_key::distance_default);
  const bool axis = law_value(m, guiding_key::form, 0.0) != 0;
  GuidingGeometry g;
  g.k = F_max / d_g;
  g.W = m.cell.W;
  g.outer = axis ? d_g : m.cell.W + d_g;
  g.taper = law_value(m, guiding_key::taper, 0.0);
  g.box = m.domain.periodic ? m.domain.side : 0.0;
  g.pairs = static_cast<PairRule>(static_cast<int>(law_value(m, guiding_key::pair, guiding_key::pair_default)));
  return g;
}

std::string HeadTailGuiding::name() const {
  switch (case_) {
    case GuidingCase::Adhesion: return "HeadTailAdhesion";
    case GuidingCase::Active: return "ActiveFollowing";
    case GuidingCase::Passive: return "PassiveFollowing";
  }
  return "";
}

template <int D>
VecD<D> HeadTailGuiding::force(const HeadTailPair<D>& p) const {
  if (!g_.acts(p.d)) return VecD<D>::Zero();
  return (-g_.magnitude(p.d) / p.d) * p.delta;  // delta points from the tail to the head: pull the head back
}

std::vector<int> end_segments(const Population& pop) {
  const int spc = pop.N - 1;
  std::vector<int> s;
  s.reserve(static_cast<size_t>(2 * pop.cells()));
  for (int c = 0; c < pop.cells(); ++c) {
    s.push_back(c * spc);
    if (spc > 1) s.push_back(c * spc + spc - 1);
  }
  return s;
}

namespace {
// end_segments(pop) in `cache`, recomputed only when the population's shape changed.
const std::vector<int>& cached_ends(const Population& pop, std::vector<int>& cache) {
  const size_t n = static_cast<size_t>(pop.cells()) * (pop.N > 2 ? 2 : 1);
  if (cache.size() != n) cache = end_segments(pop);
  return cache;
}
}  // namespace

void HeadTailGuiding::prepare(const ForceContext& ctx) {
  built_for_ = nullptr;
  if (ctx.pop.N < 2) return;
  grid_.build(ctx.pop, ctx.r, g_.end(), g_.box, &cached_ends(ctx.pop, ends_));
  built_for_ = ctx.r.data();
  rows_ = ctx.r.rows();
}

void HeadTailGuiding::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  if (ctx.pop.N < 2) return;
  NeighbourGrid local;
  const NeighbourGrid* grid = &grid_;
  if (built_for_ != ctx.r.data() || rows_ != ctx.r.rows()) {  // used without prepare() at this state
    const std::vector<int> ends = end_segments(ctx.pop);
    local.build(ctx.pop, ctx.r, g_.end(), g_.box, &ends);
    grid = &local;
  }
  const ForceContext own{ctx.pop, ctx.r, ctx.axes, grid, ctx.biofilm, nullptr};
  with_dim(ctx.r.cols(), [&](auto D) { add_forces<D.value>(own, first, last, F); });
}

template <int D>
void HeadTailGuiding::add_forces(const ForceContext& ctx, int first, int last, Positions& F) const {
  const Population& pop = ctx.pop;
  for (int c = first; c < last; ++c) {
    for_each_partner<D>(pop, ctx.r, *ctx.grid, g_, c, Role::Head, [&](const HeadTailPair<D>& p) {
      const VecD<D> f = force<D>(p);
      VecD<D> f0 = (1 - p.s) * f, f1 = p.s * f;
      if (case_ == GuidingCase::Passive) {  // steering: nothing along the body's tangent at either particle
        const VecD<D> t0 = at<D>(ctx.axes.t, p.head_row), t1 = at<D>(ctx.axes.t, p.head_row + 1);
        f0 -= t0.dot(f0) * t0;
        f1 -= t1.dot(f1) * t1;
      }
      at<D>(F, p.head_row) += f0;
      at<D>(F, p.head_row + 1) += f1;
    });
    if (case_ != GuidingCase::Adhesion) continue;  // following: the leader feels nothing
    for_each_partner<D>(pop, ctx.r, *ctx.grid, g_, c, Role::Tail, [&](const HeadTailPair<D>& p) {
      const VecD<D> f = force<D>(p);
      at<D>(F, p.tail_row) -= (1 - p.u) * f;
      at<D>(F, p.tail_row + 1) -= p.u * f;
    });
  }
}

std::vector<Key<ModelParams>> GuidingLaw::keys() const {
  return {law_value_key(key_, KeyType::Boolean, unit::none, Range::any(), 0.0,
                        case_ == GuidingCase::Adhesion ? "5.2 (case a)"
                        : case_ == GuidingCase::Active ? "5.2 (case b)"
                                                       : "5.2 (case c)",
                        doc_, "at most one of the three guiding cases")};
}

void HeadEngagement::engaged(const Population& pop, std::vector<char>& out) {
  out.assign(static_cast<size_t>(pop.cells()), 0);
  if (pop.N < 2 || pop.cells() == 0) return;
  grid_.build(pop, pop.r, g_.end(), g_.box, &cached_ends(pop, ends_));
  with_dim(pop.r.cols(), [&](auto D) {
    for (int c = 0; c < pop.cells(); ++c)
      for_each_partner<D.value>(pop, pop.r, grid_, g_, c, Role::Head, [&](const HeadTailPair<D.value>& p) {
        if (p.d < g_.end()) out[static_cast<size_t>(c)] = 1;
      });
  });
}

}  // namespace myxo
