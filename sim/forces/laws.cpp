// The registry: the list in laws.def.
#include "myxo/force_law.hpp"

#include <algorithm>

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

Key<ModelParams> law_value_key(std::string path, KeyType type, Unit u, Range range, double fallback,
                               std::string thesis, std::string doc, std::string note) {
  Key<ModelParams> k;
  k.path = std::move(path);
  k.type = type;
  k.unit = u;
  k.range = range;
  k.note = std::move(note);
  k.thesis = std::move(thesis);
  k.doc = std::move(doc);
  const std::string key = k.path;
  const bool boolean = type == KeyType::Boolean;
  k.get = [key, fallback, boolean](const ModelParams& m) -> std::optional<KeyValue> {
    const double v = law_value(m, key, fallback);
    return boolean ? KeyValue(v != 0) : KeyValue(v);
  };
  k.set = [key, boolean](ModelParams& m, const KeyValue& v) {
    m.law_values[key] = boolean ? (std::get<bool>(v) ? 1.0 : 0.0) : std::get<double>(v);
  };
  return k;
}

Key<ModelParams> law_choice_key(std::string path, std::vector<std::string> choices, double fallback, std::string thesis,
                                std::string doc) {
  const std::string key = path;
  return choice_key<ModelParams>(
      std::move(path), choices,
      [key, choices, fallback](const ModelParams& m) { return choices.at(static_cast<size_t>(law_value(m, key, fallback))); },
      [key, choices](ModelParams& m, const std::string& v) {  // the schema admits the choices only
        m.law_values[key] = static_cast<double>(std::find(choices.begin(), choices.end(), v) - choices.begin());
      },
      std::move(thesis), std::move(doc));
}

double law_value(const ModelParams& m, const std::string& path, double fallback) {
  const auto it = m.law_values.find(path);
  return it == m.law_values.end() ? fallback : it->second;
}

const ForceLaw* find_force_law(const std::string& name) {
  for (const ForceLaw* law : force_laws())
    if (name == law->name()) return law;
  return nullptr;
}

}  // namespace myxo
