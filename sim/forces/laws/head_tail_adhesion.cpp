// Guiding case (a), head-to-tail adhesion (thesis 5.2): the registered law, which also owns the keys
// the three guiding cases share (F^g_max, d_g, the form of the range, its taper, which pairs) and their
// consistency checks.
// The geometry and the force are laws/guiding.cpp's.
#include "myxo/laws/head_tail_adhesion.hpp"

namespace myxo {

namespace {
namespace gk = guiding_key;

struct Law final : GuidingLaw {
  Law()
      : GuidingLaw("HeadTailAdhesion", GuidingCase::Adhesion, gk::adhesion,
                   "head-to-tail adhesion: the head of one cell and the tail of another attract (action and reaction)") {}
  std::vector<Key<ModelParams>> keys() const override {
    std::vector<Key<ModelParams>> k = GuidingLaw::keys();
    k.push_back(law_value_key(gk::max_force, KeyType::Real, unit::pN, Range::positive(), gk::max_force_default, "5.2",
                              "largest guiding force F^g_max, reached at the outer edge of the range (guiding.form gap)"));
    k.push_back(law_value_key(gk::distance, KeyType::Real, unit::um, Range::positive(), gk::distance_default,
                              "5.2 (D28)", "guiding distance d_g: the gap d - W (form gap) or the distance d (form axis)"));
    k.push_back(law_value_key(gk::taper, KeyType::Real, unit::um, Range::between(0, 0.25), 0.0, "",
                              "width over which the force falls linearly from its edge value to zero beyond the range "
                              "(docs/MODEL.md D76)",
                              "0: the thesis's step to zero at the edge; > 0 makes the right-hand side continuous"));
    k.push_back(law_choice_key(gk::form, {"gap", "axis"}, 0, "5.2 (D28)",
                               "gap: acts for W < d < W + d_g, F^g_max at the edge; axis: W < d < d_g (d_g > cell.width), "
                               "F^g_max (d_g - W)/d_g at the edge"));
    k.push_back(law_choice_key(gk::pair, {"segments", "poles", "head_pole"}, gk::pair_default, "5.2 (D78)",
                               "which closest points of a head and a tail segment guide: segments: any; poles: the head "
                               "pole and the tail pole (P_1 = 0, P_2 = 1: end to end); head_pole: the head pole and any "
                               "point of the tail"));
    return k;
  }
  void convert(ModelParams& m, const std::set<std::string>& /*given*/) const override {
    int on = 0;
    for (const char* key : {gk::adhesion, gk::active, gk::passive}) on += law_value(m, key, 0.0) != 0;
    if (on > 1)
      throw KeyError(gk::passive, "at most one of guiding.head_tail_adhesion, guiding.active_following, "
                                  "guiding.passive_following may be true");
    if (law_value(m, gk::form, 0.0) != 0 && !(law_value(m, gk::distance, gk::distance_default) > m.cell.W))
      throw KeyError(gk::distance, "with guiding.form = \"axis\" it must exceed cell.width");
  }
};
}  // namespace

const ForceLaw& head_tail_adhesion_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
