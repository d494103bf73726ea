// Scenario files: TOML in user units -> Scenario in SI.
//
// Design: the parsed toml::table is the state. Overrides edit the table, and
// one function (convert) turns a table into a Scenario: schema check (unknown
// keys, types), unit conversion, then validate_as (ranges and cross-key
// constraints). The table after overrides is kept as Scenario::resolved_toml.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "myxo/scenario.hpp"
#include "myxo/units.hpp"

#ifndef MYXO_SCENARIO_DIR
#define MYXO_SCENARIO_DIR "scenarios"
#endif

namespace myxo {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- schema ---

enum class Type { Float, Int, Bool, String, Enum };

struct Key {
  const char* path;     // dotted
  Type type;
  const char* allowed;  // range / values, user units, as printed in errors
  std::vector<std::string> values = {};  // Enum only
};

const std::vector<Key>& schema() {
  static const std::vector<Key> keys = {
      {"description", Type::String, "one line of text"},
      {"seed", Type::Int, "integer >= 0"},
      {"threads", Type::Int, "0 (all cores) .. 1024"},

      {"cell.length", Type::Float, "> cell.width, um"},
      {"cell.width", Type::Float, "> 0 and < cell.length, um"},
      {"cell.particles", Type::Int, "2 .. 100"},
      {"cell.k_linear", Type::Float, "> 0 N/m"},
      {"cell.bending", Type::Float, "> 0 J*m (exactly one of cell.bending, cell.k_angular)"},
      {"cell.k_angular", Type::Float, "> 0 N*m (exactly one of cell.bending, cell.k_angular)"},
      {"cell.k_contact", Type::Float, "> 0 N/m"},
      {"cell.engine", Type::Enum, "distributed, rear", {"distributed", "rear"}},
      {"cell.engine_force", Type::Float, "> 0 pN"},
      {"cell.speed", Type::Float, "> 0 um/min"},

      {"reversal.enabled", Type::Bool, "true, false"},
      {"reversal.mean", Type::Float, "> 0 min"},
      {"reversal.sd", Type::Float, ">= 0 min (at most one of reversal.sd, reversal.sd_fraction)"},
      {"reversal.sd_fraction", Type::Float, ">= 0 (sd = sd_fraction * mean; at most one of reversal.sd, reversal.sd_fraction)"},

      {"domain.kind", Type::Enum, "periodic, open", {"periodic", "open"}},
      {"domain.side", Type::Float,
       ">= 2 cell.length um (exactly one of domain.side, domain.density)"},
      {"domain.density", Type::Float,
       "> 0 cm^-2, periodic only (exactly one of domain.side, domain.density)"},

      {"contacts.enabled", Type::Bool, "true, false"},
      {"contacts.bending_limiter", Type::Bool, "true, false"},
      {"contacts.parallel", Type::Enum, "thesis, interval", {"thesis", "interval"}},

      {"model.rules", Type::Enum, "chapter2, chapter3", {"chapter2", "chapter3"}},

      {"restriction.enabled", Type::Bool, "true, false"},
      {"restriction.free_tip", Type::Int, "0 .. cell.particles"},
      {"restriction.critical_force", Type::Float, "> 0 pN"},
      {"restriction.drag_ratio", Type::Float, ">= 1"},
      {"restriction.critical_angle", Type::Float, "> 0 and <= 180 degrees"},

      {"solver.integrator", Type::Enum, "dopri5, rosenbrock", {"dopri5", "rosenbrock"}},
      {"solver.atol", Type::Float, "> 0 m"},
      {"solver.max_step", Type::Float, ">= 0 s (0: W/(4 v_b))"},
      {"solver.initial_step", Type::Float, "> 0 s"},
      {"solver.min_step", Type::Float, "> 0 s and <= solver.initial_step"},

      {"init.kind", Type::Enum,
       "straight, two-random, random, aligned-random, aligned-packed, h5md, csv",
       {"straight", "two-random", "random", "aligned-random", "aligned-packed", "h5md", "csv"}},
      {"init.cells", Type::Int, "1 .. 1000000 (straight: 1, two-random: 2)"},
      {"init.offset", Type::Float, "0 .. 1 (fraction of cell.width)"},
      {"init.square", Type::Float, "> 0 um"},
      {"init.angle", Type::Float, "finite, degrees"},
      {"init.random_direction", Type::Bool, "true, false"},
      {"init.file", Type::String, "path (relative to the scenario file), required for h5md, csv"},
      {"init.frame", Type::Int, ">= -1 (-1: last frame)"},

      {"output.duration", Type::Float, "> 0 min"},
      {"output.frame_interval", Type::Float, "> 0 and <= output.duration, min"},
      {"output.fps", Type::Float, "(0, 120]"},
      {"output.colouring", Type::Enum, "plain, speed, strain, cluster, orientation",
       {"plain", "speed", "strain", "cluster", "orientation"}},
      {"output.width", Type::Int, "16 .. 7680, even"},
      {"output.height", Type::Int, "16 .. 7680, even"},
      {"output.title", Type::String, "one line of text"},
      {"output.view", Type::Enum, "top, perspective, front", {"top", "perspective", "front"}},
      {"output.camera_x", Type::Float, "finite um (the view's centre; default: the domain's)"},
      {"output.camera_y", Type::Float, "finite um (the view's centre; default: the domain's)"},
      {"output.camera_extent", Type::Float, "> 0 um (side of the square shown; default: the domain)"},
      {"output.camera_elevation", Type::Float, "5 .. 90 degrees (perspective)"},
  };
  return keys;
}

const Key* find_key(std::string_view path) {
  for (const Key& k : schema())
    if (path == k.path) return &k;
  return nullptr;
}

bool is_table_name(std::string_view name) {
  for (const Key& k : schema()) {
    std::string_view p = k.path;
    auto dot = p.find('.');
    if (dot != std::string_view::npos && p.substr(0, dot) == name) return true;
  }
  return false;
}

const char* allowed(std::string_view path) {
  const Key* k = find_key(path);
  return k ? k->allowed : "";
}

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

// Known names (full dotted paths and table names) at the level of `path`.
std::vector<std::string> siblings(std::string_view parent) {
  std::vector<std::string> out;
  for (const Key& k : schema()) {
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
  for (const Key& k : schema()) {
    consider(k.path);
    std::string p = k.path;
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

// ---------------------------------------------------------------- errors ---

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

[[noreturn]] void fail(const std::string& origin, std::string_view key, const std::string& problem,
                       std::string_view allowed_text) {
  std::string msg = origin + ": " + std::string(key) + ": " + problem;
  if (!allowed_text.empty()) msg += "; allowed: " + std::string(allowed_text);
  throw ScenarioError(one_line(msg));
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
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
  return os.str();
}

// --------------------------------------------------------- schema check ---

void check_unknown(const toml::table& t, const std::string& origin, const std::string& prefix) {
  for (auto&& [k, v] : t) {
    std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    // A quoted key containing a dot ("cell.speed" = 4) is not the dotted key.
    const bool quoted_dot = k.str().find('.') != std::string_view::npos;
    const Key* key = quoted_dot ? nullptr : find_key(path);
    if (key) {
      if (v.is_table() || v.is_array())
        fail(origin, path, "expected a " + std::string(key->type == Type::Float  ? "number"
                                                       : key->type == Type::Int  ? "integer"
                                                       : key->type == Type::Bool ? "boolean"
                                                                                 : "string") +
                               ", got " + describe(v),
             key->allowed);
      continue;
    }
    if (prefix.empty() && !quoted_dot && is_table_name(path)) {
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

// ------------------------------------------------------------ readers ---

struct Reader {
  const toml::table& root;
  const std::string& origin;

  const toml::node* node(std::string_view path) const {
    return root.at_path(path).node();
  }
  bool has(std::string_view path) const { return node(path) != nullptr; }
  // An optional length in um into `to` (m), left as it is when absent; finite, and > 0 if
  // `positive`, else out of range.
  void optional_um(std::string_view path, double& to, bool positive) const {
    if (!has(path)) return;
    const double v = num(path, 0);
    if (!(std::isfinite(v) && (!positive || v > 0))) fail(origin, path, fmt(v) + " is out of range", allowed(path));
    to = v * units::um;
  }

  [[noreturn]] void type_error(std::string_view path, const char* expected,
                               const toml::node& n) const {
    fail(origin, path, std::string("expected ") + expected + ", got " + describe(n),
         allowed(path));
  }

  double num(std::string_view path, double def) const {
    const toml::node* n = node(path);
    if (!n) return def;
    if (auto d = n->as_floating_point()) return d->get();
    if (auto i = n->as_integer()) return static_cast<double>(i->get());
    type_error(path, "a number", *n);
  }
  long long integer(std::string_view path, long long def, long long lo, long long hi) const {
    const toml::node* n = node(path);
    if (!n) return def;
    auto i = n->as_integer();
    if (!i) type_error(path, "an integer", *n);
    long long v = i->get();
    if (v < lo || v > hi) fail(origin, path, std::to_string(v) + " is out of range", allowed(path));
    return v;
  }
  bool boolean(std::string_view path, bool def) const {
    const toml::node* n = node(path);
    if (!n) return def;
    auto b = n->as_boolean();
    if (!b) type_error(path, "a boolean", *n);
    return b->get();
  }
  std::string str(std::string_view path, const std::string& def) const {
    const toml::node* n = node(path);
    if (!n) return def;
    auto s = n->as_string();
    if (!s) type_error(path, "a string", *n);
    return s->get();
  }
  std::string choice(std::string_view path, const std::string& def) const {
    std::string v = str(path, def);
    const Key* k = find_key(path);
    if (std::find(k->values.begin(), k->values.end(), v) == k->values.end())
      fail(origin, path, "\"" + v + "\" is not a known value", k->allowed);
    return v;
  }
};

// A Scenario with the TOML defaults (thesis Chapter 2, Table 2.1 and 2.3).
Scenario toml_defaults() {
  Scenario s;
  s.init.cells = 500;                       // thesis 2.3: populations of 500 cells
  s.output.duration = 4 * units::hour;      // thesis 2.3: populations over 4 h
  s.output.frame_interval = 0.5 * units::minute;  // not in the thesis
  return s;
}

InitKind init_kind(const std::string& v) {
  if (v == "straight") return InitKind::Straight;
  if (v == "two-random") return InitKind::TwoRandom;
  if (v == "random") return InitKind::Random;
  if (v == "aligned-random") return InitKind::AlignedRandom;
  if (v == "aligned-packed") return InitKind::AlignedPacked;
  if (v == "h5md") return InitKind::H5md;
  return InitKind::Csv;
}

void check_range(bool ok, const std::string& origin, std::string_view key, double user_value) {
  if (!ok) fail(origin, key, fmt(user_value) + " is out of range", allowed(key));
}

// Ranges and cross-key constraints on the SI struct; messages in user units.
void validate_as(const Scenario& s, const std::string& o) {
  using namespace units;
  const CellParams& c = s.model.cell;
  auto pos = [&](double v, std::string_view key, double user) {
    check_range(std::isfinite(v) && v > 0, o, key, user);
  };
  pos(c.W, "cell.width", to_um(c.W));
  check_range(std::isfinite(c.L) && c.L > c.W, o, "cell.length", to_um(c.L));
  check_range(c.N >= 2 && c.N <= 100, o, "cell.particles", c.N);
  pos(c.k_l, "cell.k_linear", c.k_l);
  if (s.bending_B != 0)
    pos(s.bending_B, "cell.bending", s.bending_B);
  else
    pos(c.k_a, "cell.k_angular", c.k_a);
  pos(c.k_c, "cell.k_contact", c.k_c);
  pos(c.F_e, "cell.engine_force", to_pN(c.F_e));
  pos(c.v_b, "cell.speed", to_um_per_min(c.v_b));

  const ReversalParams& r = s.model.reversal;
  pos(r.mean, "reversal.mean", to_min(r.mean));
  check_range(std::isfinite(r.sd) && r.sd >= 0, o, "reversal.sd", to_min(r.sd));

  const DomainParams& d = s.model.domain;
  if (!(std::isfinite(d.side) && d.side >= 2 * c.L))
    fail(o, "domain.side",
         fmt(to_um(d.side)) +
             " um is out of range (a cell must not touch its own periodic image; from "
             "domain.density the side is sqrt(init.cells/density))",
         allowed("domain.side"));

  const RestrictionParams& rs = s.model.restriction;
  if (rs.enabled)  // unused otherwise: an N = 2 rod without restriction needs no free_tip
    check_range(rs.free_tip >= 0 && rs.free_tip <= c.N, o, "restriction.free_tip", rs.free_tip);
  pos(rs.F_c, "restriction.critical_force", to_pN(rs.F_c));
  check_range(std::isfinite(rs.drag_ratio) && rs.drag_ratio >= 1, o, "restriction.drag_ratio", rs.drag_ratio);
  check_range(std::isfinite(rs.alpha_c) && rs.alpha_c > 0 && rs.alpha_c <= M_PI + 1e-12, o,
              "restriction.critical_angle", to_degree(rs.alpha_c));

  const SolverParams& sv = s.model.solver;
  if (sv.integrator != "dopri5" && sv.integrator != "rosenbrock")
    fail(o, "solver.integrator", "\"" + sv.integrator + "\" is not a known value",
         allowed("solver.integrator"));
  pos(sv.atol, "solver.atol", sv.atol);
  check_range(std::isfinite(sv.max_step) && sv.max_step >= 0, o, "solver.max_step", sv.max_step);
  pos(sv.initial_step, "solver.initial_step", sv.initial_step);
  check_range(std::isfinite(sv.min_step) && sv.min_step > 0 && sv.min_step <= sv.initial_step, o,
              "solver.min_step", sv.min_step);

  const InitParams& in = s.init;
  check_range(in.cells >= 1 && in.cells <= 1000000, o, "init.cells", in.cells);
  if (in.kind == InitKind::Straight && in.cells != 1)
    fail(o, "init.cells", std::to_string(in.cells) + " cells with init.kind = \"straight\"",
         "1 for straight");
  if (in.kind == InitKind::TwoRandom && in.cells != 2)
    fail(o, "init.cells", std::to_string(in.cells) + " cells with init.kind = \"two-random\"",
         "2 for two-random");
  check_range(std::isfinite(in.offset_fraction) && in.offset_fraction >= 0 &&
                  in.offset_fraction <= 1,
              o, "init.offset", in.offset_fraction);
  check_range(std::isfinite(in.square) && in.square >= 0, o, "init.square", to_um(in.square));
  check_range(std::isfinite(in.angle), o, "init.angle", to_degree(in.angle));
  if ((in.kind == InitKind::H5md || in.kind == InitKind::Csv) && in.file.empty())
    fail(o, "init.file", "missing (init.kind = \"h5md\" or \"csv\" needs a file)",
         allowed("init.file"));
  check_range(in.frame >= -1, o, "init.frame", in.frame);

  const OutputParams& out = s.output;
  pos(out.duration, "output.duration", to_min(out.duration));
  if (!(std::isfinite(out.frame_interval) && out.frame_interval > 0 &&
        out.frame_interval <= out.duration))
    fail(o, "output.frame_interval",
         fmt(to_min(out.frame_interval)) + " is out of range (output.duration is " +
             fmt(to_min(out.duration)) + " min)",
         allowed("output.frame_interval"));
  check_range(std::isfinite(out.fps) && out.fps > 0 && out.fps <= 120, o, "output.fps", out.fps);
  const Key* col = find_key("output.colouring");
  if (std::find(col->values.begin(), col->values.end(), out.colouring) == col->values.end())
    fail(o, "output.colouring", "\"" + out.colouring + "\" is not a known value", col->allowed);
  check_range(out.width >= 16 && out.width <= 7680 && out.width % 2 == 0, o, "output.width",
              out.width);
  check_range(out.height >= 16 && out.height <= 7680 && out.height % 2 == 0, o, "output.height",
              out.height);
  if (out.title.find('\n') != std::string::npos)
    fail(o, "output.title", "contains a line break", allowed("output.title"));
  const Key* view = find_key("output.view");
  if (std::find(view->values.begin(), view->values.end(), out.view) == view->values.end())
    fail(o, "output.view", "\"" + out.view + "\" is not a known value", view->allowed);
  check_range(out.camera_elevation >= 5 * degree && out.camera_elevation <= 90 * degree, o,
              "output.camera_elevation", to_degree(out.camera_elevation));
  if (s.description.find('\n') != std::string::npos)
    fail(o, "description", "contains a line break", allowed("description"));
  check_range(s.threads >= 0 && s.threads <= 1024, o, "threads", s.threads);
}

std::string base_dir_of(const std::string& source) {
  if (source.empty() || source.front() == '-') return "";  // "--set", "<text>" etc.
  return fs::path(source).parent_path().string();
}

std::string resolve_path(const std::string& file, const std::string& base_dir) {
  fs::path p(file);
  if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  return (ec ? p : abs).lexically_normal().string();
}

// Table -> Scenario. `origin` names the source in messages; relative paths are
// resolved against `base_dir`; `source` and `name` are copied.
Scenario convert(toml::table t, const std::string& origin, const std::string& base_dir,
                 const std::string& source, const std::string& name) {
  using namespace units;
  check_unknown(t, origin, "");
  const Reader rd{t, origin};
  Scenario s = toml_defaults();
  s.name = name;
  s.source = source;

  s.description = rd.str("description", "");
  s.seed = static_cast<uint64_t>(
      rd.integer("seed", static_cast<long long>(s.seed), 0, std::numeric_limits<long long>::max()));
  s.threads = static_cast<int>(rd.integer("threads", s.threads, 0, 1024));

  CellParams& c = s.model.cell;
  c.L = rd.num("cell.length", to_um(c.L)) * um;
  c.W = rd.num("cell.width", to_um(c.W)) * um;
  c.N = static_cast<int>(rd.integer("cell.particles", c.N, 2, 100));
  c.k_l = rd.num("cell.k_linear", c.k_l);
  if (rd.has("cell.bending") && rd.has("cell.k_angular"))
    fail(origin, "cell.bending", "given together with cell.k_angular", allowed("cell.bending"));
  if (rd.has("cell.bending")) {
    s.bending_B = rd.num("cell.bending", 0);
    if (!(std::isfinite(s.bending_B) && s.bending_B > 0))
      check_range(false, origin, "cell.bending", s.bending_B);
  } else {
    c.k_a = rd.num("cell.k_angular", c.k_a);
  }
  c.k_c = rd.num("cell.k_contact", c.k_c);
  c.engine = rd.choice("cell.engine", "distributed") == "rear" ? EngineKind::Rear
                                                                 : EngineKind::Distributed;
  c.F_e = rd.num("cell.engine_force", to_pN(c.F_e)) * pN;
  c.v_b = rd.num("cell.speed", to_um_per_min(c.v_b)) * um_per_min;

  ReversalParams& r = s.model.reversal;
  r.enabled = rd.boolean("reversal.enabled", r.enabled);
  r.mean = rd.num("reversal.mean", to_min(r.mean)) * minute;
  if (rd.has("reversal.sd") && rd.has("reversal.sd_fraction"))
    fail(origin, "reversal.sd", "given together with reversal.sd_fraction", allowed("reversal.sd"));
  if (rd.has("reversal.sd_fraction")) {  // thesis 4.2: "The standard deviation of T_R was chosen to be 0.2T_R"
    const double f = rd.num("reversal.sd_fraction", 0);
    if (!(std::isfinite(f) && f >= 0)) check_range(false, origin, "reversal.sd_fraction", f);
    r.sd = f * r.mean;
  } else {
    r.sd = rd.num("reversal.sd", to_min(r.sd)) * minute;
  }

  s.init.kind = init_kind(rd.choice("init.kind", "random"));
  s.init.cells = static_cast<int>(rd.integer("init.cells", s.init.cells, 1, 1000000));
  s.init.offset_fraction = rd.num("init.offset", s.init.offset_fraction);
  rd.optional_um("init.square", s.init.square, true);
  s.init.angle = rd.num("init.angle", 0) * degree;
  s.init.random_direction = rd.boolean("init.random_direction", s.init.random_direction);
  std::string file = rd.str("init.file", "");
  if (!file.empty()) {
    s.init.file = resolve_path(file, base_dir);
    t.at_path("init.file").as_string()->get() = s.init.file;  // self-contained record
  }
  s.init.frame = static_cast<int>(rd.integer("init.frame", s.init.frame, -1,
                                             std::numeric_limits<int>::max()));

  DomainParams& d = s.model.domain;
  d.periodic = rd.choice("domain.kind", "periodic") == "periodic";
  const bool has_side = rd.has("domain.side"), has_density = rd.has("domain.density");
  if (has_side && has_density)
    fail(origin, "domain.side", "given together with domain.density", allowed("domain.side"));
  if (has_density) {
    if (!d.periodic)
      fail(origin, "domain.density", "only for domain.kind = \"periodic\"",
           allowed("domain.density"));
    double rho = rd.num("domain.density", 0);
    if (!(std::isfinite(rho) && rho > 0)) check_range(false, origin, "domain.density", rho);
    d.side = std::sqrt(s.init.cells / (rho * per_cm2));
  } else if (has_side) {
    d.side = rd.num("domain.side", 0) * um;
  } else {
    // thesis 2.3: density 5e6 cm^-2 (100 um for 500 cells)
    d.side = std::sqrt(s.init.cells / (5e6 * per_cm2));
    if (!d.periodic) d.side = std::max(d.side, 2 * c.L);
  }

  s.model.contacts = rd.boolean("contacts.enabled", s.model.contacts);
  s.model.bending_limiter = rd.boolean("contacts.bending_limiter", s.model.bending_limiter);
  s.model.parallel_contacts = rd.choice("contacts.parallel", "thesis") == "interval" ? ParallelContacts::Interval
                                                                                   : ParallelContacts::Thesis;
  s.model.rules = rd.choice("model.rules", "chapter2") == "chapter3" ? Rules::Chapter3 : Rules::Chapter2;

  RestrictionParams& rs = s.model.restriction;
  rs.enabled = rd.boolean("restriction.enabled", rs.enabled);
  rs.free_tip = static_cast<int>(rd.integer("restriction.free_tip", rs.free_tip, 0, 100));
  rs.F_c = rd.num("restriction.critical_force", to_pN(rs.F_c)) * pN;
  rs.drag_ratio = rd.num("restriction.drag_ratio", rs.drag_ratio);
  rs.alpha_c = rd.num("restriction.critical_angle", to_degree(rs.alpha_c)) * degree;

  SolverParams& sv = s.model.solver;
  sv.integrator = rd.choice("solver.integrator", sv.integrator);
  sv.atol = rd.num("solver.atol", sv.atol);
  sv.max_step = rd.num("solver.max_step", sv.max_step);
  sv.initial_step = rd.num("solver.initial_step", sv.initial_step);
  sv.min_step = rd.num("solver.min_step", sv.min_step);

  OutputParams& out = s.output;
  out.duration = rd.num("output.duration", to_min(out.duration)) * minute;
  out.frame_interval = rd.num("output.frame_interval", to_min(out.frame_interval)) * minute;
  out.fps = rd.num("output.fps", out.fps);
  out.colouring = rd.choice("output.colouring", out.colouring);
  out.width = static_cast<int>(rd.integer("output.width", out.width, 0, 1 << 20));
  out.height = static_cast<int>(rd.integer("output.height", out.height, 0, 1 << 20));
  out.title = rd.str("output.title", "");
  out.view = rd.choice("output.view", out.view);
  rd.optional_um("output.camera_x", out.camera_x, false);  // absent: automatic
  rd.optional_um("output.camera_y", out.camera_y, false);
  rd.optional_um("output.camera_extent", out.camera_extent, true);
  out.camera_elevation = rd.num("output.camera_elevation", to_degree(out.camera_elevation)) * degree;

  validate_as(s, origin);

  std::ostringstream os;
  os << t;
  s.resolved_toml = os.str() + "\n";
  return s;
}

toml::table parse_table(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(text, std::string_view(origin));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(one_line(origin + ":" + std::to_string(b.line) + ":" +
                                 std::to_string(b.column) +
                                 ": TOML syntax error: " + std::string(e.description())));
  }
}

std::string stem_of(const std::string& origin) {
  return fs::path(origin).stem().string();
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
    throw ScenarioError(origin + ": \"" + one_line(assignment) +
                        "\": expected section.key=value");
  const std::string path = trim(std::string_view(assignment).substr(0, eq));
  const std::string text = trim(std::string_view(assignment).substr(eq + 1));
  const Key* key = find_key(path);
  if (!key) {
    std::string what = is_table_name(path) ? "is a table, set one of its keys" : "unknown key";
    std::string sug = suggestion(path);
    if (!is_table_name(path) && !sug.empty()) what += " (did you mean " + sug + "?)";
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
  const bool stringy = key->type == Type::String || key->type == Type::Enum;
  if (stringy && (!ok || !parsed["v"].is_string())) {
    parsed = toml::table{};
    parsed.insert("v", text);
    ok = true;
  }
  if (!ok) fail(origin, path, "cannot parse \"" + one_line(text) + "\" as a TOML value", key->allowed);
  if (parsed["v"].is_table() || parsed["v"].is_array())
    fail(origin, path, "expected a single value, got " + describe(*parsed.get("v")), key->allowed);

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
  // Mutually exclusive pairs: the override replaces the other key.
  static const std::pair<const char*, const char*> pairs[] = {
      {"bending", "k_angular"}, {"side", "density"}, {"sd", "sd_fraction"}};
  for (auto [a, b] : pairs) {
    if (leaf == a) target->erase(b);
    if (leaf == b) target->erase(a);
  }
}

void apply_all(Scenario& s, const std::vector<std::string>& assignments) {
  toml::table t = parse_table(s.resolved_toml, s.source.empty() ? "<scenario>" : s.source);
  for (const std::string& a : assignments) set_in_table(t, a);
  s = convert(std::move(t), "--set", base_dir_of(s.source), s.source, s.name);
}

}  // namespace

Scenario parse_scenario(const std::string& toml_text, const std::string& origin) {
  toml::table t = parse_table(toml_text, origin);
  return convert(std::move(t), origin, base_dir_of(origin), origin, stem_of(origin));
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
  std::ifstream in(p, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_scenario(buf.str(), p);
}

void apply_override(Scenario& s, const std::string& assignment) { apply_all(s, {assignment}); }

void apply_overrides(Scenario& s, const std::vector<std::string>& assignments) {
  apply_all(s, assignments);
}

void validate(const Scenario& s) { validate_as(s, s.source.empty() ? "<scenario>" : s.source); }

std::string scenarios_dir() {
  const char* env = std::getenv("MYXO_SCENARIOS");
  if (env && *env) return env;
  return MYXO_SCENARIO_DIR;
}

std::vector<std::string> scenario_keys() {
  std::vector<std::string> out;
  for (const Key& k : schema()) out.emplace_back(k.path);
  return out;
}

}  // namespace myxo
