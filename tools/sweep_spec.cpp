// Sweep specs: reading and checking a spec file, the run names, the expansion into runs and the
// table header (myxo/sweep.hpp, docs/SWEEP.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "myxo/output.hpp"
#include "myxo/scenario.hpp"
#include "sweep_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;

namespace sweep_detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void fail(const std::string& origin, const std::string& key, const std::string& problem,
          const std::string& allowed) {
  std::string msg = origin + ": " + key + ": " + problem;
  if (!allowed.empty()) msg += "; allowed: " + allowed;
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  throw ScenarioError(msg);
}

std::string display_text(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (auto s = t["v"].value<std::string>()) return *s;
  } catch (const toml::parse_error&) {
  }
  return text;
}

std::string orientation_name(const std::string& o) {
  if (o == "pole") return "pole_to_pole";
  if (o == "leading") return "leading_segment";
  return "";
}

std::string unit_of(const std::string& key) { return scenario_key_unit(key); }

std::vector<Job> expand_jobs(const SweepSpec& spec, const std::string& out_dir) {
  for (const auto& [k, vals] : spec.axes)
    if (vals.empty()) fail("<sweep>", "axes." + k, "empty list", "one or more values");
  std::vector<uint64_t> seeds = spec.seeds;
  if (seeds.empty()) {
    Scenario s = load_scenario(spec.scenario);
    if (!spec.sets.empty()) apply_overrides(s, spec.sets);
    seeds.push_back(s.seed);
  }
  std::vector<Job> jobs;
  std::vector<size_t> idx(spec.axes.size(), 0);
  while (true) {
    std::vector<std::pair<std::string, std::string>> values;
    for (size_t a = 0; a < spec.axes.size(); ++a) values.emplace_back(spec.axes[a].first, spec.axes[a].second[idx[a]]);
    for (uint64_t seed : seeds) {
      Job j;
      j.values = values;
      std::vector<std::pair<std::string, std::string>> shown;
      for (const auto& [k, v] : values) {
        j.row.params[k] = display_text(v);
        shown.emplace_back(k, display_text(v));
      }
      j.row.seed = seed;
      j.row.dir = out_dir.empty() ? "" : (fs::path(out_dir) / sweep_run_name(shown, seed)).string();
      j.row.status = "pending";
      j.row.final_alignment = j.row.mean_alignment = j.row.mean_speed_over_vb = j.row.mean_max_cluster_size =
          j.row.wall_s = kNaN;
      jobs.push_back(std::move(j));
    }
    // Odometer: last axis fastest.
    size_t a = spec.axes.size();
    while (a > 0) {
      --a;
      if (++idx[a] < spec.axes[a].second.size()) break;
      idx[a] = 0;
      if (a == 0) return jobs;
    }
    if (spec.axes.empty()) return jobs;
  }
}

}  // namespace sweep_detail

namespace {

using sweep_detail::fail;
using sweep_detail::Job;

// Shortest text that reads back as the same double, kept a TOML float.
std::string float_text(double v) {
  char buf[64];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
  return s;
}

// TOML text of a scalar node (strings quoted), or "" if it is not a scalar.
std::string value_text(const toml::node& n) {
  if (auto v = n.as_floating_point()) return float_text(v->get());
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  if (n.is_string()) {  // a TOML basic string
    std::string out = "\"";
    for (char c : n.as_string()->get()) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(c));
        out += buf;
      } else {
        out += c;
      }
    }
    return out + "\"";
  }
  return "";
}

std::string strip_set_origin(std::string msg) {
  const std::string p = "--set: ";
  if (msg.rfind(p, 0) == 0) msg.erase(0, p.size());
  return msg;
}

}  // namespace

std::string sweep_run_name(const std::vector<std::pair<std::string, std::string>>& params, uint64_t seed) {
  std::string raw, name;
  for (const auto& [k, v] : params) raw += k + "=" + v + "_";
  raw += "seed=" + std::to_string(seed);
  bool changed = false;
  for (char c : raw) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-' ||
                    c == '=';
    name += ok ? c : '-';
    changed |= !ok;
  }
  if (name.size() > 200) {
    name.resize(200);
    changed = true;
  }
  if (changed) {  // FNV-1a of the exact text keeps sanitised names distinct
    uint32_t h = 2166136261u;
    for (char c : raw) h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
    char buf[16];
    std::snprintf(buf, sizeof buf, "~%08x", h);
    name += buf;
  }
  return name;
}

std::vector<SweepRow> expand_sweep(const SweepSpec& spec, const std::string& out_dir) {
  std::vector<SweepRow> rows;
  for (Job& j : sweep_detail::expand_jobs(spec, out_dir)) rows.push_back(std::move(j.row));
  return rows;
}

std::string sweep_table_header(const SweepSpec& spec) {
  std::string h = "run";
  for (const auto& [k, v] : spec.axes) {
    const std::string u = sweep_detail::unit_of(k);
    h += "," + output::csv_field(k + (u.empty() ? "" : "[" + u + "]"));
  }
  return h + ",seed,final_alignment[1],mean_alignment[1],mean_speed_over_vb[1],mean_max_cluster_size[cells],"
             "s_lead[um],s_trail[um],s_trail_over_s_lead[1],wall[s],skipped,status";
}

void check_sweep(const SweepSpec& spec, const std::string& origin) {
  if (spec.scenario.empty()) fail(origin, "scenario", "missing", "a scenario file or shipped name");
  if (sweep_detail::orientation_name(spec.orientation).empty())
    fail(origin, "orientation", "'" + spec.orientation + "' is not allowed", "pole, leading");
  if (!(spec.skip_min >= 0) || !std::isfinite(spec.skip_min))
    fail(origin, "skip", output::number(spec.skip_min) + " is out of range", ">= 0 min");
  if (spec.plot != "final_alignment" && spec.plot != "flailing_ratio")
    fail(origin, "plot", "'" + spec.plot + "' is not allowed", "final_alignment, flailing_ratio");
  if (spec.parallel < 0 || spec.parallel > 1024)
    fail(origin, "parallel", std::to_string(spec.parallel) + " is out of range", "0 (all cores) .. 1024");
  std::set<uint64_t> seen_seeds;
  for (uint64_t s : spec.seeds)
    if (!seen_seeds.insert(s).second) fail(origin, "seeds", "duplicate seed " + std::to_string(s), "distinct seeds");
  std::set<std::string> keys;
  for (const auto& [k, vals] : spec.axes) {
    if (!keys.insert(k).second) fail(origin, "axes." + k, "duplicate axis", "each key once");
    if (k == "seed") fail(origin, "axes.seed", "seeds are not an axis; use the top-level list", "seeds = [1, 2, 3]");
    if (vals.empty()) fail(origin, "axes." + k, "empty list", "one or more values");
    std::set<std::string> seen;
    for (const std::string& v : vals)
      if (!seen.insert(sweep_detail::display_text(v)).second) fail(origin, "axes." + k, "duplicate value " + v, "distinct values");
  }
  Scenario base;
  try {
    base = load_scenario(spec.scenario);
  } catch (const ScenarioError& e) {
    fail(origin, "scenario", e.what());
  }
  try {
    if (!spec.sets.empty()) apply_overrides(base, spec.sets);
  } catch (const ScenarioError& e) {
    throw ScenarioError(origin + ": set: " + strip_set_origin(e.what()));
  }
  for (const auto& [k, vals] : spec.axes)
    for (const std::string& v : vals) {
      try {
        Scenario s = base;
        apply_override(s, k + "=" + v);
      } catch (const ScenarioError& e) {
        throw ScenarioError(origin + ": axes: " + strip_set_origin(e.what()));
      }
    }
}

SweepSpec load_sweep(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open sweep spec");
  std::ostringstream buf;
  buf << in.rdbuf();
  toml::table t;
  try {
    t = toml::parse(buf.str(), std::string_view(path));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                        ": TOML syntax error: " + std::string(e.description()));
  }
  static const char* allowed = "scenario, seeds, set, skip, orientation, parallel, plot, axes";
  SweepSpec spec;
  bool have_scenario = false;
  for (auto&& [key, node] : t) {
    const std::string k(key.str());
    if (k == "scenario") {
      auto v = node.value<std::string>();
      if (!node.is_string() || v->empty()) fail(path, k, "expected a non-empty string", "a scenario file or shipped name");
      spec.scenario = *v;
      have_scenario = true;
    } else if (k == "seeds") {
      const toml::array* a = node.as_array();
      if (!a || a->empty()) fail(path, k, "expected a non-empty array of integers", "integers >= 0");
      for (const toml::node& e : *a) {
        if (!e.is_integer() || e.as_integer()->get() < 0)
          fail(path, k, "expected integers >= 0, got '" + value_text(e) + "'", "integers >= 0");
        spec.seeds.push_back(static_cast<uint64_t>(e.as_integer()->get()));
      }
    } else if (k == "set") {
      const toml::array* a = node.as_array();
      if (!a) fail(path, k, "expected an array of strings", "[\"section.key=value\", ...]");
      for (const toml::node& e : *a) {
        if (!e.is_string()) fail(path, k, "expected strings, got '" + value_text(e) + "'", "[\"section.key=value\", ...]");
        spec.sets.push_back(e.as_string()->get());
      }
    } else if (k == "skip") {
      if (!node.is_number()) fail(path, k, "expected a number", ">= 0 min");
      spec.skip_min = node.value<double>().value();
    } else if (k == "orientation") {
      if (!node.is_string()) fail(path, k, "expected a string", "pole, leading");
      spec.orientation = node.as_string()->get();
    } else if (k == "plot") {
      if (!node.is_string()) fail(path, k, "expected a string", "final_alignment, flailing_ratio");
      spec.plot = node.as_string()->get();
    } else if (k == "parallel") {
      if (!node.is_integer()) fail(path, k, "expected an integer", "0 (all cores) .. 1024");
      const int64_t p = node.as_integer()->get();
      if (p < 0 || p > 1024) fail(path, k, std::to_string(p) + " is out of range", "0 (all cores) .. 1024");
      spec.parallel = static_cast<int>(p);
    } else if (k == "axes") {
      const toml::table* axes = node.as_table();
      if (!axes) fail(path, k, "expected a table", "[axes] \"section.key\" = [values]");
      // Axes in file order (the first one is the plot's x axis); toml++ tables are sorted.
      std::vector<std::pair<toml::source_position, std::string>> order;
      for (auto&& [ak, an] : *axes) order.emplace_back(ak.source().begin, std::string(ak.str()));
      std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) {
        return x.first.line != y.first.line ? x.first.line < y.first.line : x.first.column < y.first.column;
      });
      for (const auto& [pos, ak] : order) {
        const toml::node& an = *axes->get(ak);
        if (an.is_table())
          fail(path, "axes." + ak, "is a table; quote dotted keys", "\"section.key\" = [values]");
        const toml::array* a = an.as_array();
        if (!a) fail(path, "axes." + ak, "expected an array of values", "\"section.key\" = [values]");
        if (a->empty()) fail(path, "axes." + ak, "empty list", "one or more values");
        std::vector<std::string> vals;
        for (const toml::node& e : *a) {
          const std::string text = value_text(e);
          if (text.empty()) fail(path, "axes." + ak, "expected scalar values, got an array or table", "numbers, strings, booleans");
          vals.push_back(text);
        }
        spec.axes.emplace_back(ak, std::move(vals));
      }
    } else {
      fail(path, k, "unknown key", allowed);
    }
  }
  if (!have_scenario) fail(path, "scenario", "missing", "a scenario file or shipped name");
  // A scenario path relative to the spec file's directory, if that file exists.
  std::error_code ec;
  const fs::path rel = fs::path(path).parent_path() / spec.scenario;
  if (fs::path(spec.scenario).is_relative() && fs::is_regular_file(rel, ec)) spec.scenario = rel.string();
  check_sweep(spec, path);
  return spec;
}

}  // namespace myxo
