// Scenario files: TOML in user units -> Scenario in SI.
//
// The parsed toml::table is the state. Overrides edit the table, and one function (convert)
// turns a table into a Scenario: structure check (unknown keys, types), then every given key
// read, checked against its range (check.cpp) and stored in SI through its schema record
// (schema.cpp, the force laws' files), then what is derived from several keys, then the
// constraints between keys. The table after overrides is kept as Scenario::resolved_toml.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "check.hpp"
#include "input_text.hpp"
#include "myxo/input_file.hpp"
#include "myxo/force_law.hpp"
#include "schema.hpp"

#ifndef MYXO_SCENARIO_DIR
#define MYXO_SCENARIO_DIR "scenarios"
#endif

namespace myxo {
namespace {

namespace fs = std::filesystem;
using check::fail;
using schema::SKey;

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// Known names (full dotted paths and table names) at the level of `parent`.
std::vector<std::string> siblings(std::string_view parent) {
  std::vector<std::string> out;
  for (const SKey& k : schema::keys()) {
    std::string_view p = k.path;
    auto dot = p.find('.');
    std::string name;
    if (parent.empty())
      name = std::string(dot == std::string_view::npos ? p : p.substr(0, dot));
    else if (dot != std::string_view::npos && p.substr(0, dot) == parent)
      name = std::string(p.substr(dot + 1));
    else
      continue;
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

std::string suggestion(std::string_view path) {
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  auto consider = [&](const std::string& cand) {
    size_t d = edit_distance(path, cand);
    if (d < best_d) best_d = d, best = cand;
  };
  for (const SKey& k : schema::keys()) {
    consider(k.path);
    const std::string& p = k.path;
    if (auto dot = p.find('.'); dot != std::string::npos) {
      consider(p.substr(0, dot));
      // A known key in the wrong table: suggest by the last component too.
      std::string leaf = p.substr(dot + 1);
      std::string_view pv = path;
      auto pd = pv.rfind('.');
      if ((pd == std::string_view::npos ? pv : pv.substr(pd + 1)) == leaf) {
        best_d = 0;
        best = p;
      }
    }
  }
  if (best_d <= std::max<size_t>(2, path.size() / 3)) return best;
  return "";
}

std::string describe(const toml::node& n) {
  std::ostringstream os;
  os << n.type();
  if (n.is_value()) {
    os << " ";
    n.visit([&](const auto& x) {
      if constexpr (toml::is_value<decltype(x)>) os << x;  // strings print quoted
    });
  }
  return input_file::shown(os.str());  // a 200 kB string is not echoed whole
}

const char* type_word(KeyType t) {
  switch (t) {
    case KeyType::Real: return "a number";
    case KeyType::Integer: return "an integer";
    case KeyType::Boolean: return "a boolean";
    default: return "a string";
  }
}

void check_unknown(const toml::table& t, const std::string& origin, const std::string& prefix) {
  for (auto&& [k, v] : t) {
    std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    // A quoted key containing a dot ("cell.speed" = 4) is not the dotted key.
    const bool quoted_dot = k.str().find('.') != std::string_view::npos;
    const SKey* key = quoted_dot ? nullptr : schema::find(path);
    if (key) {
      if (v.is_table() || v.is_array())
        fail(origin, path, std::string("expected ") + type_word(key->type) + ", got " + describe(v), allowed_text(*key));
      continue;
    }
    if (prefix.empty() && !quoted_dot && schema::is_table_name(path)) {
      if (!v.is_table()) fail(origin, path, "expected a table, got " + describe(v), "[" + path + "]");
      check_unknown(*v.as_table(), origin, path);
      continue;
    }
    std::string what = v.is_table() ? "unknown table" : "unknown key";
    std::string sug = suggestion(path);
    if (!sug.empty() && sug != path) what += " (did you mean " + sug + "?)";
    fail(origin, path, what, join(siblings(prefix)));
  }
}

// The node's value as the key's type, in user units. Throws on a wrong type.
KeyValue read_value(const SKey& k, const toml::node& n, const std::string& origin) {
  auto wrong = [&]() { fail(origin, k.path, std::string("expected ") + type_word(k.type) + ", got " + describe(n), allowed_text(k)); };
  switch (k.type) {
    case KeyType::Real:
      if (auto d = n.as_floating_point()) return d->get();
      if (auto i = n.as_integer()) return static_cast<double>(i->get());
      break;
    case KeyType::Integer:
      if (auto i = n.as_integer()) return static_cast<long long>(i->get());
      break;
    case KeyType::Boolean:
      if (auto b = n.as_boolean()) return b->get();
      break;
    case KeyType::Text:
    case KeyType::Choice:
      if (auto s = n.as_string()) return std::string(s->get());
      break;
  }
  wrong();
  return {};
}

// Table -> Scenario. `origin` names the source in messages; relative paths are resolved against
// `base_dir`; `source` and `name` are copied.
Scenario convert(toml::table t, const std::string& origin, const std::string& base_dir, const std::string& source,
                 const std::string& name) {
  check_unknown(t, origin, "");
  Scenario s = schema::defaults();
  s.name = name;
  s.source = source;
  std::set<std::string> given;
  for (const SKey& k : schema::keys()) {
    const toml::node* n = t.at_path(k.path).node();
    if (!n) continue;
    if (!k.excludes.empty() && t.at_path(k.excludes).node() && !given.count(k.excludes))
      fail(origin, k.path, "given together with " + k.excludes, allowed_text(k));
    KeyValue v = read_value(k, *n, origin);
    check::value(k, v, origin);
    if (auto* x = std::get_if<double>(&v)) *x *= k.unit.si;
    k.set(s, v);
    given.insert(k.path);
  }
  try {
    schema::finish(s, given, base_dir);
  } catch (const KeyError& e) {
    fail(origin, e.key, e.what(), schema::allowed(e.key));
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::runtime_error& e) {
    // A derived parameter failed (fuzzing found cell.bending with cell.length < cell.width: the
    // cantilever calibration does not deflect). The keys' own checks name the key; else one line.
    check::all(s, origin);
    throw ScenarioError(origin + ": the given keys give no valid model: " + e.what());
  }
  if (given.count("init.file")) t.at_path("init.file").as_string()->get() = s.init.file;  // self-contained record
  check::all(s, origin);

  std::ostringstream os;
  os << t;
  s.resolved_toml = os.str() + "\n";
  return s;
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

toml::table parse_table(const std::string& text, const std::string& origin) {
  input_text::check_nesting(text, origin);  // before toml++: its recursion has no depth limit for keys
  try {
    return toml::parse(text, std::string_view(origin));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(one_line(origin + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                                 ": TOML syntax error: " + std::string(e.description())));
  }
}

// True when the table (or a table in it) holds a value: "[cell]" alone is no key.
bool has_value(const toml::table& t) {
  for (auto&& [k, v] : t) {
    (void)k;
    if (!v.is_table() || has_value(*v.as_table())) return true;
  }
  return false;
}

std::string base_dir_of(const std::string& source) {
  if (source.empty() || source.front() == '-') return "";  // "--set", "<text>" etc.
  return fs::path(source).parent_path().string();
}

std::string trim(std::string_view s) {
  const char* ws = " \t\r\n";
  auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return "";
  auto e = s.find_last_not_of(ws);
  return std::string(s.substr(b, e - b + 1));
}

// Sets one "section.key=value" in the table. Errors name origin "--set".
void set_in_table(toml::table& t, const std::string& assignment) {
  const std::string origin = "--set";
  auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw ScenarioError(origin + ": \"" + one_line(assignment) + "\": expected section.key=value");
  const std::string path = trim(std::string_view(assignment).substr(0, eq));
  const std::string text = trim(std::string_view(assignment).substr(eq + 1));
  const SKey* key = schema::find(path);
  if (!key) {
    const bool table = schema::is_table_name(path);
    std::string what = table ? "is a table, set one of its keys" : "unknown key";
    std::string sug = suggestion(path);
    if (!table && !sug.empty()) what += " (did you mean " + sug + "?)";
    auto dot = path.find('.');
    fail(origin, path.empty() ? std::string("\"\"") : path, what,
         join(siblings(dot == std::string::npos ? "" : path.substr(0, dot))));
  }

  // The value as TOML; strings may be bare words.
  toml::table parsed;
  bool ok = false;
  try {
    parsed = toml::parse("v = " + text, std::string_view("--set"));
    ok = parsed.size() == 1 && parsed.contains("v");
  } catch (const toml::parse_error&) {
    ok = false;
  }
  const bool stringy = key->type == KeyType::Text || key->type == KeyType::Choice;
  if (stringy && (!ok || !parsed["v"].is_string())) {
    parsed = toml::table{};
    parsed.insert("v", text);
    ok = true;
  }
  if (!ok) fail(origin, path, "cannot parse \"" + one_line(text) + "\" as a TOML value", allowed_text(*key));
  if (parsed["v"].is_table() || parsed["v"].is_array())
    fail(origin, path, "expected a single value, got " + describe(*parsed.get("v")), allowed_text(*key));

  // Navigate / create the table and store the value.
  toml::table* target = &t;
  std::string leaf = path;
  if (auto dot = path.find('.'); dot != std::string::npos) {
    std::string section = path.substr(0, dot);
    leaf = path.substr(dot + 1);
    toml::node* sec = t.get(section);
    if (!sec) {
      t.insert(section, toml::table{});
      sec = t.get(section);
    }
    if (!sec->is_table()) fail(origin, section, "is not a table in the scenario file", "");
    target = sec->as_table();
  }
  parsed.get("v")->visit([&](const auto& v) {
    if constexpr (toml::is_value<decltype(v)>) target->insert_or_assign(leaf, v);
  });
  // An exclusive pair: the override replaces the other key (same table in every pair).
  if (!key->excludes.empty()) target->erase(key->excludes.substr(key->excludes.find('.') + 1));
}

void apply_all(Scenario& s, const std::vector<std::string>& assignments) {
  toml::table t = parse_table(s.resolved_toml, s.source.empty() ? "<scenario>" : s.source);
  for (const std::string& a : assignments) set_in_table(t, a);
  s = convert(std::move(t), "--set", base_dir_of(s.source), s.source, s.name);
}

}  // namespace

Scenario parse_scenario(const std::string& toml_text, const std::string& origin) {
  toml::table t = parse_table(toml_text, origin);
  return convert(std::move(t), origin, base_dir_of(origin), origin, fs::path(origin).stem().string());
}

Scenario load_scenario(const std::string& path) {
  std::string p = path;
  std::error_code ec;
  if (!fs::exists(p, ec) && p.find('/') == std::string::npos) {
    // A bare name: look in the shipped scenarios ("movie-2.6" or "movie-2.6.toml").
    fs::path dir = scenarios_dir();
    if (fs::exists(dir / (p + ".toml"), ec))
      p = (dir / (p + ".toml")).string();
    else if (fs::exists(dir / p, ec))
      p = (dir / p).string();
  }
  if (!fs::exists(p, ec)) throw ScenarioError(path + ": cannot open scenario file");
  toml::table t = parse_table(input_text::read_file(p), p);
  if (!has_value(t))  // parse_scenario("") keeps giving the defaults (tests); a file must say something
    throw ScenarioError(p + ": no keys: an empty scenario would run the 500-cell 4 h default; write at least one key");
  return convert(std::move(t), p, base_dir_of(p), p, fs::path(p).stem().string());
}

void apply_override(Scenario& s, const std::string& assignment) { apply_all(s, {assignment}); }

void apply_overrides(Scenario& s, const std::vector<std::string>& assignments) { apply_all(s, assignments); }

void validate(const Scenario& s) { check::all(s, s.source.empty() ? "<scenario>" : s.source); }

std::string scenarios_dir() {
  const char* env = std::getenv("MYXO_SCENARIOS");
  if (env && *env) return env;
  return MYXO_SCENARIO_DIR;
}

std::string scenario_key_unit(const std::string& key) {
  const SKey* k = schema::find(key);
  return k ? k->unit.name : "";
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> out;
  for (const SKey& k : schema::keys()) out.push_back(k.path);
  return out;
}

}  // namespace myxo
