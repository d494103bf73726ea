// Guiding case (b), active following (thesis 5.2): only the follower's head is pulled towards the
// leader's tail (F_H^g of Fig 5.1); the leader feels nothing. Term: HeadTailGuiding (laws/guiding.cpp).
#include "myxo/laws/guiding.hpp"

namespace myxo {

const ForceLaw& active_following_law() {
  static const GuidingLaw law("ActiveFollowing", GuidingCase::Active, guiding_key::active,
                              "active following: only the follower's head is pulled towards the leader's tail");
  return law;
}

}  // namespace myxo
