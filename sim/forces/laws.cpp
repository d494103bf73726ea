// The registry: the list in laws.def.
#include "myxo/force_law.hpp"

namespace myxo {

#define MYXO_FORCE_LAW(name) const ForceLaw& name##_law();
#include "laws.def"
#undef MYXO_FORCE_LAW

const std::vector<const ForceLaw*>& force_laws() {
  static const std::vector<const ForceLaw*> laws = {
#define MYXO_FORCE_LAW(name) &name##_law(),
#include "laws.def"
#undef MYXO_FORCE_LAW
  };
  return laws;
}

const ForceLaw* find_force_law(const std::string& name) {
  for (const ForceLaw* law : force_laws())
    if (name == law->name()) return law;
  return nullptr;
}

}  // namespace myxo
