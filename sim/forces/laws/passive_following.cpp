// Guiding case (c), passive following or steering (thesis 5.2): only the component of the active
// following force normal to the follower's body at its head (F_H^{g,n} of Fig 5.1), so the head is
// turned but never pushed along the axis. Term: HeadTailGuiding (laws/guiding.cpp).
#include "myxo/laws/guiding.hpp"

namespace myxo {

const ForceLaw& passive_following_law() {
  static const GuidingLaw law("PassiveFollowing", GuidingCase::Passive, guiding_key::passive,
                              "passive following (steering): the active following force's component normal to the follower's body");
  return law;
}

}  // namespace myxo
