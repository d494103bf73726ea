#pragma once
// One scenario key, written once: its dotted path, type, user unit (the factor to SI), allowed
// range, thesis reference and meaning, and where its SI value lives in the target struct.
// The scenario reader, the range checks, the error messages, summary.json and the key tables of
// docs/SCENARIOS.md all come from these records (the core's keys in sim/scenario/schema.cpp,
// each force law's in its own file).
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "myxo/units.hpp"

namespace myxo {

enum class KeyType { Real, Integer, Boolean, Text, Choice };

// User unit: value_user * si = value_SI.
struct Unit {
  const char* name = "";
  double si = 1.0;
};

namespace unit {  // the factors are units.hpp's: the one place user units become SI
inline constexpr Unit none{"", 1.0};
inline constexpr Unit um{"um", units::um};
inline constexpr Unit pN{"pN", units::pN};
inline constexpr Unit minute{"min", units::minute};
inline constexpr Unit degree{"degrees", units::degree};
inline constexpr Unit um_per_min{"um/min", units::um_per_min};
inline constexpr Unit per_cm2{"cm^-2", units::per_cm2};
inline constexpr Unit N_per_m{"N/m", 1.0};
inline constexpr Unit N_m{"N*m", 1.0};
inline constexpr Unit J_m{"J*m", 1.0};
inline constexpr Unit metre{"m", 1.0};
inline constexpr Unit second{"s", 1.0};
}  // namespace unit

// Allowed values of a number, in user units; an infinite bound is no bound.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range positive() { return {0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range at_least(double v) { return {v, std::numeric_limits<double>::infinity(), false, false}; }
  static Range between(double a, double b) { return {a, b, false, false}; }
  static Range any() { return {}; }
  bool contains(double v) const {  // numbers must be finite
    if (!std::isfinite(v)) return false;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

using KeyValue = std::variant<double, long long, bool, std::string>;

// What a key is, whatever it is stored in.
struct KeyInfo {
  std::string path;   // dotted: "cell.k_linear"
  KeyType type = KeyType::Real;
  Unit unit = unit::none;
  Range range = Range::any();
  std::string note;   // words after the range in the allowed text ("exactly one of ...")
  std::vector<std::string> choices;  // Choice only
  std::string thesis; // where the thesis states it ("Table 2.1", "3.2"); "" = not in the thesis
  std::string doc;    // what it is
  std::string excludes;  // a key that may not be given with this one; an override replaces it
};

template <class Target>
struct Key : KeyInfo {
  // The SI value in the target (nullopt: not set, e.g. an input-only key that was not given).
  std::function<std::optional<KeyValue>(const Target&)> get;
  // Stores the SI value (numbers already multiplied by unit.si).
  std::function<void(Target&, const KeyValue&)> set;
};

inline std::string format_number(double v) {  // %g; whole numbers up to 1e9 in full
  char buf[64];
  if (std::abs(v) < 1e9 && v == std::floor(v))
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "> 0 N/m", "2 .. 100", "> 0 and <= 180 degrees", "finite um".
inline std::string range_text(const Range& r, const char* unit_name) {
  // Bounds at the integer limits only guard a conversion: not worth printing.
  const bool lo = std::isfinite(r.lo) && r.lo > -2147483647.0, hi = std::isfinite(r.hi) && r.hi < 2147483647.0;
  std::string s;
  if (lo && hi && !r.lo_open && !r.hi_open)
    s = format_number(r.lo) + " .. " + format_number(r.hi);
  else if (lo && hi)
    s = std::string(r.lo_open ? "> " : ">= ") + format_number(r.lo) + " and " + (r.hi_open ? "< " : "<= ") +
        format_number(r.hi);
  else if (lo)
    s = std::string(r.lo_open ? "> " : ">= ") + format_number(r.lo);
  else if (hi)
    s = std::string(r.hi_open ? "< " : "<= ") + format_number(r.hi);
  else
    s = "finite";
  if (unit_name && *unit_name) s += std::string(" ") + unit_name;
  return s;
}

// The allowed text of a key, as printed in errors and in docs/SCENARIOS.md: "> 0 N/m",
// "2 .. 100", ">= 0 min (at most one of ...)", "distributed, rear".
template <class Target>
std::string allowed_text(const Key<Target>& k) {
  std::string s;
  if (k.type == KeyType::Choice) {
    for (size_t i = 0; i < k.choices.size(); ++i) s += (i ? ", " : "") + k.choices[i];
  } else if (k.type == KeyType::Boolean) {
    s = "true, false";
  } else if (k.type == KeyType::Text) {
    s = k.note;
    return s;
  } else {
    s = range_text(k.range, k.unit.name);
  }
  if (!k.note.empty()) s += (s.empty() ? "" : " ") + std::string("(") + k.note + ")";
  return s;
}

// Builders for the common kinds of key. `field` maps the target to the SI storage.
template <class Target, class Field>
Key<Target> real_key(std::string path, Unit u, Range range, Field field, std::string thesis, std::string doc,
                     std::string note = "") {
  Key<Target> k;
  k.path = std::move(path);
  k.type = KeyType::Real;
  k.unit = u;
  k.range = range;
  k.note = std::move(note);
  k.thesis = std::move(thesis);
  k.doc = std::move(doc);
  k.get = [field](const Target& t) -> std::optional<KeyValue> {
    return KeyValue(field(const_cast<Target&>(t)));
  };
  k.set = [field](Target& t, const KeyValue& v) { field(t) = std::get<double>(v); };
  return k;
}

template <class Target, class Field>
Key<Target> int_key(std::string path, Range range, Field field, std::string thesis, std::string doc,
                    std::string note = "") {
  Key<Target> k;
  k.path = std::move(path);
  k.type = KeyType::Integer;
  k.range = range;
  k.note = std::move(note);
  k.thesis = std::move(thesis);
  k.doc = std::move(doc);
  k.get = [field](const Target& t) -> std::optional<KeyValue> {
    return KeyValue(static_cast<long long>(field(const_cast<Target&>(t))));
  };
  k.set = [field](Target& t, const KeyValue& v) {
    field(t) = static_cast<std::decay_t<decltype(field(t))>>(std::get<long long>(v));
  };
  return k;
}

template <class Target, class Field>
Key<Target> bool_key(std::string path, Field field, std::string thesis, std::string doc) {
  Key<Target> k;
  k.path = std::move(path);
  k.type = KeyType::Boolean;
  k.thesis = std::move(thesis);
  k.doc = std::move(doc);
  k.get = [field](const Target& t) -> std::optional<KeyValue> { return KeyValue(field(const_cast<Target&>(t))); };
  k.set = [field](Target& t, const KeyValue& v) { field(t) = std::get<bool>(v); };
  return k;
}

// A choice stored as an enum or a string: to_text / from_text convert.
template <class Target, class Get, class Set>
Key<Target> choice_key(std::string path, std::vector<std::string> choices, Get to_text, Set from_text,
                       std::string thesis, std::string doc) {
  Key<Target> k;
  k.path = std::move(path);
  k.type = KeyType::Choice;
  k.choices = std::move(choices);
  k.thesis = std::move(thesis);
  k.doc = std::move(doc);
  k.get = [to_text](const Target& t) -> std::optional<KeyValue> { return KeyValue(std::string(to_text(t))); };
  k.set = [from_text](Target& t, const KeyValue& v) { from_text(t, std::get<std::string>(v)); };
  return k;
}

}  // namespace myxo
