// The key tables of docs/SCENARIOS.md, made from the schema (test_scenario checks the file
// against them; `myxo keys` prints them).
#include <map>
#include <sstream>

#include "myxo/force_law.hpp"
#include "schema.hpp"

namespace myxo {
namespace {

std::string type_name(const schema::SKey& k) {
  switch (k.type) {
    case KeyType::Real: return *k.unit.name ? k.unit.name : "number";
    case KeyType::Integer: return "integer";
    case KeyType::Boolean: return "boolean";
    case KeyType::Text: return "text";
    case KeyType::Choice: return "choice";
  }
  return "";
}

std::string default_text(const schema::SKey& k, const Scenario& d) {
  const std::optional<KeyValue> v = k.get(d);
  if (!v) return "(not set)";
  if (auto x = std::get_if<double>(&*v)) return format_number(*x / k.unit.si);
  if (auto i = std::get_if<long long>(&*v)) return std::to_string(*i);
  if (auto b = std::get_if<bool>(&*v)) return *b ? "true" : "false";
  return "`\"" + std::get<std::string>(*v) + "\"`";
}

// The law that owns a key, or "core".
std::string owner(const std::string& path) {
  for (const ForceLaw* law : force_laws())
    for (const auto& k : law->keys())
      if (k.path == path) return std::string("`") + law->name() + "`";
  return "core";
}

}  // namespace

std::string scenario_keys_markdown() {
  const Scenario d = schema::defaults();
  std::map<std::string, std::vector<const schema::SKey*>> by_section;
  std::vector<std::string> order;
  for (const schema::SKey& k : schema::keys()) {
    const auto dot = k.path.find('.');
    const std::string section = dot == std::string::npos ? "" : k.path.substr(0, dot);
    if (!by_section.count(section)) order.push_back(section);
    by_section[section].push_back(&k);
  }
  std::ostringstream os;
  for (const std::string& section : order) {
    os << "### " << (section.empty() ? std::string("Top level") : "`[" + section + "]`") << "\n\n";
    os << "| key | unit | default | allowed | thesis | owner | meaning |\n|---|---|---|---|---|---|---|\n";
    for (const schema::SKey* k : by_section[section])
      os << "| `" << k->path << "` | " << type_name(*k) << " | " << default_text(*k, d) << " | " << allowed_text(*k)
         << " | " << (k->thesis.empty() ? "not stated" : k->thesis) << " | " << owner(k->path) << " | " << k->doc
         << " |\n";
    os << "\n";
  }
  return os.str();
}

}  // namespace myxo
