#include "check.hpp"

#include <algorithm>
#include <cmath>

#include "myxo/laws/substratum.hpp"
#include "myxo/laws/surface_tension.hpp"
#include "myxo/units.hpp"

namespace myxo::check {
namespace {

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

[[noreturn]] void out_of_range(const std::string& origin, std::string_view key, const std::string& shown) {
  fail(origin, key, shown + " is out of range", schema::allowed(key));
}

// In SI: a user value equal to a bound converts to exactly the bound's SI value.
bool in_range_si(const Range& r, double si_value, double factor) {
  if (std::isnan(si_value)) return false;
  Range s = r;
  s.lo = std::isfinite(r.lo) ? r.lo * factor : r.lo;
  s.hi = std::isfinite(r.hi) ? r.hi * factor : r.hi;
  return s.contains(si_value);
}

}  // namespace

void fail(const std::string& origin, std::string_view key, const std::string& problem, std::string_view allowed_text) {
  std::string msg = origin + ": " + std::string(key) + ": " + problem;
  if (!allowed_text.empty()) msg += "; allowed: " + std::string(allowed_text);
  throw ScenarioError(one_line(msg));
}

void value(const schema::SKey& k, const KeyValue& v, const std::string& origin) {
  switch (k.type) {
    case KeyType::Real: {
      const double x = std::get<double>(v);
      if (!k.range.contains(x)) out_of_range(origin, k.path, format_number(x));
      break;
    }
    case KeyType::Integer: {
      const long long x = std::get<long long>(v);
      if (!k.range.contains(static_cast<double>(x))) out_of_range(origin, k.path, std::to_string(x));
      break;
    }
    case KeyType::Choice: {
      const std::string& x = std::get<std::string>(v);
      if (std::find(k.choices.begin(), k.choices.end(), x) == k.choices.end())
        fail(origin, k.path, "\"" + x + "\" is not a known value", allowed_text(k));
      break;
    }
    case KeyType::Text:
      if (std::get<std::string>(v).find('\n') != std::string::npos)
        fail(origin, k.path, "contains a line break", allowed_text(k));
      break;
    case KeyType::Boolean:
      break;
  }
}

void all(const Scenario& s, const std::string& origin) {
  for (const schema::SKey& k : schema::keys()) {
    const std::optional<KeyValue> v = k.get(s);
    if (!v) continue;
    if (k.type == KeyType::Real) {
      const double x = std::get<double>(*v);
      if (!in_range_si(k.range, x, k.unit.si)) out_of_range(origin, k.path, format_number(x / k.unit.si));
    } else {
      value(k, *v, origin);
    }
  }
  cross_keys(s, origin);
}

void cross_keys(const Scenario& s, const std::string& o) {
  using namespace units;
  const CellParams& c = s.model.cell;
  if (!(c.L > c.W)) out_of_range(o, "cell.length", format_number(to_um(c.L)));
  const DomainParams& d = s.model.domain;
  if (!(std::isfinite(d.side) && d.side >= 2 * c.L))
    fail(o, "domain.side",
         format_number(to_um(d.side)) +
             " um is out of range (a cell must not touch its own periodic image; from "
             "domain.density the side is sqrt(init.cells/density))",
         schema::allowed("domain.side"));
  const RestrictionParams& rs = s.model.restriction;
  if (rs.enabled && rs.free_tip > c.N) out_of_range(o, "restriction.free_tip", std::to_string(rs.free_tip));
  const SolverParams& sv = s.model.solver;
  if (!(sv.min_step <= sv.initial_step)) out_of_range(o, "solver.min_step", format_number(sv.min_step));
  const InitParams& in = s.init;
  if (in.kind == InitKind::Straight && in.cells != 1)
    fail(o, "init.cells", std::to_string(in.cells) + " cells with init.kind = \"straight\"", "1 for straight");
  if (in.kind == InitKind::TwoRandom && in.cells != 2)
    fail(o, "init.cells", std::to_string(in.cells) + " cells with init.kind = \"two-random\"", "2 for two-random");
  if ((in.kind == InitKind::H5md || in.kind == InitKind::Csv) && in.file.empty())
    fail(o, "init.file", "missing (init.kind = \"h5md\" or \"csv\" needs a file)", schema::allowed("init.file"));
  if (in.kind == InitKind::Dropped && scene_dim(s.model) != 3)
    fail(o, "init.kind", "\"dropped\" needs model.dim = 3", schema::allowed("init.kind"));
  // A 2D start laid on the substratum must touch it (D68): the lift stays below d_e.
  const double d_e = law_value(s.model, surface_key::separation, surface_key::separation_default);
  if (scene_dim(s.model) == 3 && in.roughness > 0 && !(in.roughness < d_e))
    fail(o, "init.roughness",
         format_number(to_um(in.roughness)) + " um is out of range (surface_tension.separation d_e is " +
             format_number(to_um(d_e)) + " um)",
         "0 <= init.roughness < surface_tension.separation");
  if (in.kind == InitKind::Dropped && !s.model.domain.periodic)
    fail(o, "init.kind", "\"dropped\" needs domain.kind = \"periodic\"", schema::allowed("init.kind"));
  const OutputParams& out = s.output;
  if (!(out.frame_interval <= out.duration))
    fail(o, "output.frame_interval",
         format_number(to_min(out.frame_interval)) + " is out of range (output.duration is " +
             format_number(to_min(out.duration)) + " min)",
         schema::allowed("output.frame_interval"));
  if (!(out.duration / out.frame_interval <= schema::kMaxFrames))
    fail(o, "output.frame_interval",
         format_number(to_min(out.frame_interval)) + " is out of range (" + format_number(out.duration / out.frame_interval) +
             " frames over output.duration = " + format_number(to_min(out.duration)) + " min; at most " +
             format_number(schema::kMaxFrames) + " frames)",
         schema::allowed("output.frame_interval"));
  if (out.width % 2 != 0) out_of_range(o, "output.width", std::to_string(out.width));
  if (out.height % 2 != 0) out_of_range(o, "output.height", std::to_string(out.height));
}

}  // namespace myxo::check
