#pragma once
// Short-range guiding (thesis 5.2, Fig 5.1): the geometry shared by the three guiding cases and by
// reversal suppression (5.3). Between the head segment of one cell (the segment at its leading
// pole: segment 0 for k^e = +1) and the tail segment of another or the same cell, at a smallest
// distance d inside the guiding range, the collision response works in reverse: k^g (d - W)
// attracting, k^g = F^g_max / d_g, split (1-P), P over each segment's ends (docs/MODEL.md D28, D29).
//   (a) HeadTailAdhesion  the force on the head and its reaction on the tail (action and reaction)
//   (b) ActiveFollowing   only the force on the follower's head
//   (c) PassiveFollowing  only the component of (b) normal to the follower's body (its tangent
//                         t_i at each head particle): steering, never a push along the axis
// Keys (values in ModelParams::law_values): guiding.head_tail_adhesion, guiding.active_following,
// guiding.passive_following (at most one), guiding.max_force, guiding.distance, guiding.form,
// guiding.taper, guiding.pair.
#include <vector>

#include "myxo/force_law.hpp"
#include "myxo/neighbour_grid.hpp"

namespace myxo {

enum class GuidingCase { Adhesion, Active, Passive };

// Which head/tail segment pairs guide (D78), by where their closest points lie: anywhere on the two
// segments ("segments"), at both poles ("poles": P_1 = 0 at the head pole, P_2 = 1 at the tail
// pole, end to end), or at the head pole and anywhere on the tail segment ("head_pole").
enum class PairRule { Segments = 0, Poles = 1, HeadPole = 2 };

namespace guiding_key {  // the keys' dotted paths and SI defaults
inline constexpr const char* adhesion = "guiding.head_tail_adhesion";
inline constexpr const char* active = "guiding.active_following";
inline constexpr const char* passive = "guiding.passive_following";
inline constexpr const char* max_force = "guiding.max_force";
inline constexpr const char* distance = "guiding.distance";
inline constexpr const char* form = "guiding.form";  // law_values: 0 = "gap", 1 = "axis"
inline constexpr const char* taper = "guiding.taper";  // D76: 0 = the thesis's step to zero at the edge
inline constexpr const char* pair = "guiding.pair";    // D78, law_values: PairRule as a number
inline constexpr double max_force_default = 200e-12;  // thesis 5.2: 200 pN unless a movie says 100 or 1000
inline constexpr double distance_default = 0.25e-6;   // thesis 5.2 "2.5 um (i.e. half of ... W)": W/2, D28
inline constexpr double pair_default = 1;              // PairRule::Poles: the thesis's end-to-end pairs, D78
}  // namespace guiding_key
// Reversal suppression (thesis 5.3, D30): a scenario key of the reversal events (Boolean, in
// ModelParams::law_values), whose "head in interaction" is this file's HeadEngagement.
inline constexpr const char* reversal_suppression_key = "reversal.suppression";

// Where the force acts and how strong it is. form "gap" (D28, default): d_g is the gap d - W, the
// force acts for W < d < W + d_g and reaches F^g_max at d = W + d_g. form "axis" (the thesis's words
// read literally): d_g is the axis distance, the force acts for W < d < d_g (d_g > W) and reaches
// F^g_max (d_g - W)/d_g at its edge. taper (D76, default 0): the thesis's force drops from its edge
// value to zero at d = outer; with taper > 0 it falls linearly to zero over outer < d < outer +
// taper instead, so the right-hand side is continuous (the thesis's law is the limit taper -> 0).
struct GuidingGeometry {
  double k = 0;      // k^g = F^g_max / d_g, N/m
  double W = 0;      // cell width, m
  double outer = 0;  // the thesis range's outer bound on d, m
  double taper = 0;  // width of the linear fall to zero beyond outer, m (0: the thesis's step)
  double box = 0;    // periodic side, 0: open plane
  PairRule pairs = PairRule::Poles;  // D78: which closest points count (the key's default)

  static GuidingGeometry from(const ModelParams& m);  // from the guiding.* keys
  // Where the force ends: outer + taper.
  double end() const { return outer + taper; }
  // The pair is inside the guiding range (the force may act): W < d < end().
  bool acts(double d) const { return d > W && d < end(); }
  // The magnitude of the attraction at distance d (N): k (d - W) inside the thesis range, the
  // edge value k (outer - W) falling linearly to 0 over the taper, 0 outside.
  double magnitude(double d) const {
    if (!acts(d)) return 0;
    if (d <= outer) return k * (d - W);
    return k * (outer - W) * (end() - d) / taper;  // taper > 0 here, since d < outer + taper
  }
};

// One head-tail pair as seen from the head: first rows of the head and tail segments, the closest
// points' parameters on each (P_1 = s on the head, P_2 = u on the tail), their distance, the
// vector from the tail's closest point to the head's (minimum image), and whether each closest
// point is its segment's pole (the head's leading particle, the tail's trailing one; both: an
// end-to-end pair, D78). The one pair search that finds them (laws/guiding.cpp,
// for_each_partner) serves the forces and HeadEngagement.
template <int D>
struct HeadTailPair {
  int head_row, tail_row;
  double s, u, d;
  VecD<D> delta;
  bool head_pole, tail_pole;
};

// Segment index (within its cell) of the head and the tail: the segments at the leading and the
// trailing pole. For k^e = 1 particle 0 leads: head segment 0, tail segment N-2.
inline int head_segment(const Population& pop, int c) { return pop.ke[c] > 0 ? 0 : pop.N - 2; }
inline int tail_segment(const Population& pop, int c) { return pop.ke[c] > 0 ? pop.N - 2 : 0; }

class HeadTailGuiding final : public ForceTerm {
 public:
  HeadTailGuiding(GuidingCase c, const GuidingGeometry& g) : case_(c), g_(g) {}
  std::string name() const override;
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  // Its broad phase: a grid over the two end segments of every cell (the only ones that can be a
  // head or a tail), built at ctx.r with the law's reach. add() without it builds one itself.
  void prepare(const ForceContext& ctx) override;
  bool needs_grid() const override { return true; }
  bool own_broad_phase() const override { return true; }
  double reach() const override { return g_.end(); }
 private:
  // The force on the head segment of a pair: k^g (d - W) towards the tail, zero outside the range.
  template <int D>
  VecD<D> force(const HeadTailPair<D>& p) const;
  template <int D>
  void add_forces(const ForceContext& ctx, int first, int last, Positions& F) const;
  GuidingCase case_;
  GuidingGeometry g_;
  NeighbourGrid grid_;
  std::vector<int> ends_;  // end_segments() of the population last prepared
  const double* built_for_ = nullptr;  // ctx.r.data() of the evaluation grid_ was built at
  long rows_ = 0;
};

// The end segments of every cell (0 and N-2: a head or a tail whichever way the cell glides),
// ascending: the members of the guiding broad phase.
std::vector<int> end_segments(const Population& pop);

// A registered guiding law: its name, its case and its switch (a Boolean key); the three law files
// (laws/head_tail_adhesion.cpp, active_following.cpp, passive_following.cpp) are instances.
class GuidingLaw : public ForceLaw {
 public:
  GuidingLaw(const char* name, GuidingCase c, const char* key, const char* doc)
      : name_(name), case_(c), key_(key), doc_(doc) {}
  const char* name() const override { return name_; }
  std::vector<Key<ModelParams>> keys() const override;
  bool needed(const ModelParams& m) const override { return law_value(m, key_, 0.0) != 0 && m.cell.N >= 2; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    return std::make_unique<HeadTailGuiding>(case_, GuidingGeometry::from(m));
  }

 private:
  const char *name_;
  GuidingCase case_;
  const char *key_, *doc_;
};

// Which cells have their head in a head-to-tail interaction (thesis 5.3, reversal suppression;
// D30): the head segment within d < end() of a tail segment (contact d <= W included), among the
// pairs guiding.pair lets guide (D78). Used by the reversal events through a callback, so they
// never see forces. Owns its broad phase.
class HeadEngagement {
 public:
  explicit HeadEngagement(const GuidingGeometry& g) : g_(g) {}
  // out[c] = 1 when cell c's head is engaged at pop.r, else 0 (pop.cells() entries).
  void engaged(const Population& pop, std::vector<char>& out);

 private:
  GuidingGeometry g_;
  NeighbourGrid grid_;
  std::vector<int> ends_;  // end_segments() of the population last seen
};

}  // namespace myxo
