// The core's scenario keys (cell geometry and engine, reversals, domain, rules, solver, initial
// state, output), written once each: unit, range, thesis reference, meaning and where the SI
// value lives. The force laws' keys come from the registry (force_law.hpp).
#include "schema.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "myxo/force_law.hpp"
#include "myxo/laws/guiding.hpp"
#include "myxo/units.hpp"

namespace myxo::schema {
namespace {

using S = Scenario;

SKey text_key(std::string path, std::string note, std::string doc, std::string& (*field)(S&)) {
  SKey k;
  k.path = std::move(path);
  k.type = KeyType::Text;
  k.note = std::move(note);
  k.doc = std::move(doc);
  k.get = [field](const S& s) -> std::optional<KeyValue> { return KeyValue(field(const_cast<S&>(s))); };
  k.set = [field](S& s, const KeyValue& v) { field(s) = std::get<std::string>(v); };
  return k;
}

template <class Field>
SKey string_choice(std::string path, std::vector<std::string> values, Field field, std::string thesis,
                   std::string doc) {
  return choice_key<S>(std::move(path), std::move(values), [field](const S& s) { return field(const_cast<S&>(s)); },
                       [field](S& s, const std::string& v) { field(s) = v; }, std::move(thesis), std::move(doc));
}

// A key read only from the file (not stored as itself): absent from get() unless given.
SKey input_only(SKey k) {
  k.get = [](const S&) -> std::optional<KeyValue> { return std::nullopt; };
  return k;
}

// A key whose stored value `unset` means "not given" (automatic).
template <class Field>
SKey optional_real(std::string path, Unit u, Range r, Field field, double unset, std::string doc) {
  SKey k = real_key<S>(std::move(path), u, r, field, "", std::move(doc));
  k.get = [field, unset](const S& s) -> std::optional<KeyValue> {
    const double v = field(const_cast<S&>(s));
    if (v == unset || (std::isnan(unset) && std::isnan(v))) return std::nullopt;
    return KeyValue(v);
  };
  return k;
}

SKey lift(const Key<ModelParams>& law) {
  SKey k;
  static_cast<KeyInfo&>(k) = law;
  k.get = [g = law.get](const S& s) { return g(s.model); };
  k.set = [st = law.set](S& s, const KeyValue& v) { st(s.model, v); };
  return k;
}

const char* init_kind_text(InitKind k) {
  switch (k) {
    case InitKind::Straight: return "straight";
    case InitKind::TwoRandom: return "two-random";
    case InitKind::Random: return "random";
    case InitKind::AlignedRandom: return "aligned-random";
    case InitKind::AlignedPacked: return "aligned-packed";
    case InitKind::Spiral: return "spiral";
    case InitKind::H5md: return "h5md";
    case InitKind::Csv: return "csv";
    case InitKind::Dropped: return "dropped";
  }
  return "random";
}

InitKind init_kind(const std::string& v) {
  for (InitKind k : {InitKind::Straight, InitKind::TwoRandom, InitKind::Random, InitKind::AlignedRandom,
                     InitKind::AlignedPacked, InitKind::Spiral, InitKind::H5md, InitKind::Csv, InitKind::Dropped})
    if (v == init_kind_text(k)) return k;
  return InitKind::Csv;
}

std::vector<SKey> core_keys() {
  std::vector<SKey> k;
  k.push_back(text_key("description", "one line of text", "shown by `myxo list`", [](S& s) -> std::string& { return s.description; }));
  {
    SKey seed = int_key<S>("seed", Range::at_least(0), [](S& s) -> uint64_t& { return s.seed; }, "", "random seed");
    seed.range.hi = static_cast<double>(std::numeric_limits<long long>::max());
    seed.note = "";
    k.push_back(seed);
  }
  k.push_back(int_key<S>("threads", Range::between(0, 1024), [](S& s) -> int& { return s.threads; }, "",
                         "OpenMP threads", "0: all cores"));

  k.push_back(real_key<S>("cell.length", unit::um, Range::positive(), [](S& s) -> double& { return s.model.cell.L; },
                          "Table 2.1", "cell length L", "more than cell.width"));
  k.push_back(real_key<S>("cell.width", unit::um, Range::positive(), [](S& s) -> double& { return s.model.cell.W; },
                          "Table 2.1", "cell width W", "less than cell.length"));
  k.push_back(int_key<S>("cell.particles", Range::between(2, 100), [](S& s) -> int& { return s.model.cell.N; },
                         "Table 2.1", "particles per cell N"));
  k.push_back(choice_key<S>(
      "cell.engine", {"distributed", "rear"},
      [](const S& s) { return s.model.cell.engine == EngineKind::Rear ? "rear" : "distributed"; },
      [](S& s, const std::string& v) { s.model.cell.engine = v == "rear" ? EngineKind::Rear : EngineKind::Distributed; },
      "2.2", "engine: DistributedEngine or RearEngine"));
  k.push_back(real_key<S>("cell.engine_force", unit::pN, Range::positive(),
                          [](S& s) -> double& { return s.model.cell.F_e; }, "Table 2.1", "engine force F^e per cell"));
  k.push_back(real_key<S>("cell.speed", unit::um_per_min, Range::positive(),
                          [](S& s) -> double& { return s.model.cell.v_b; }, "Table 2.1",
                          "free gliding speed v_b (sets zeta^t = (F^e/N)/v_b)"));

  k.push_back(bool_key<S>("reversal.enabled", [](S& s) -> bool& { return s.model.reversal.enabled; }, "2.2",
                          "cells reverse"));
  k.push_back(real_key<S>("reversal.mean", unit::minute, Range::positive(),
                          [](S& s) -> double& { return s.model.reversal.mean; }, "Table 2.1", "mean reversal period T_R"));
  {
    SKey sd = real_key<S>("reversal.sd", unit::minute, Range::at_least(0), [](S& s) -> double& { return s.model.reversal.sd; },
                          "Table 2.1", "standard deviation of T_R",
                          "at most one of reversal.sd, reversal.sd_fraction");
    sd.excludes = "reversal.sd_fraction";
    k.push_back(sd);
    // Read after reversal.mean: sd = sd_fraction * mean (thesis 4.2: "0.2T_R").
    SKey f = real_key<S>("reversal.sd_fraction", unit::none, Range::at_least(0),
                         [](S& s) -> double& { return s.model.reversal.sd; }, "4.2",
                         "standard deviation as a fraction of the mean",
                         "sd = sd_fraction * mean; at most one of reversal.sd, reversal.sd_fraction");
    f.excludes = "reversal.sd";
    f.set = [](S& s, const KeyValue& v) { s.model.reversal.sd = std::get<double>(v) * s.model.reversal.mean; };
    k.push_back(input_only(f));
  }
  // Kept in law_values (the reversal events read it; the guiding geometry says which heads are held).
  k.push_back(lift(law_value_key(reversal_suppression_key, KeyType::Boolean, unit::none, Range::any(), 0.0, "5.3 (D30)",
                                 "a cell whose head is in a head-to-tail interaction (d < W + d_g + taper from a tail, "
                                 "guiding.distance, guiding.form, guiding.taper, among the pairs guiding.pair counts) does not reverse; "
                                 "its clock restarts")));

  k.push_back(string_choice("init.kind", {"straight", "two-random", "random", "aligned-random", "aligned-packed", "spiral", "h5md", "csv", "dropped"},
                            [](S& s) -> std::string { return init_kind_text(s.init.kind); }, "2.3", "initial configuration"));
  k.back().set = [](S& s, const KeyValue& v) { s.init.kind = init_kind(std::get<std::string>(v)); };
  k.push_back(int_key<S>("init.cells", Range::between(1, 1000000), [](S& s) -> int& { return s.init.cells; }, "2.3",
                         "number of cells", "straight: 1, two-random: 2"));
  k.back().unit = Unit{"cells", 1.0};
  k.push_back(real_key<S>("init.offset", unit::none, Range::between(0, 1),
                          [](S& s) -> double& { return s.init.offset_fraction; }, "2.3",
                          "straight: trailing particle offset", "fraction of cell.width"));
  k.push_back(optional_real("init.square", unit::um, Range::positive(), [](S& s) -> double& { return s.init.square; }, 0.0,
                            "two-random: side of the square of the leading particles (default: cell.length)"));
  k.push_back(real_key<S>("init.angle", unit::degree, Range::any(), [](S& s) -> double& { return s.init.angle; }, "",
                          "straight: orientation of the cell axis"));
  k.push_back(bool_key<S>("init.random_direction", [](S& s) -> bool& { return s.init.random_direction; }, "",
                          "aligned kinds: each cell heads +x or -x at random (false: all +x)"));
  k.push_back(text_key("init.file", "path (relative to the scenario file), required for h5md, csv",
                       "h5md / csv: the file to start from", [](S& s) -> std::string& { return s.init.file; }));
  k.push_back(optional_real("init.height", unit::um, Range{0, 1e4, true, false}, [](S& s) -> double& { return s.init.height; }, 0.0,
                            "dropped: top of the slab the cells start in (default: 0.01 cells/um^3 over the box, docs/MODEL.md D68)"));
  k.back().thesis = "6.2";
  k.push_back(real_key<S>("init.roughness", unit::um, Range::at_least(0),
                          [](S& s) -> double& { return s.init.roughness; }, "",
                          "model.dim = 3: a 2D start's particles lie at W/2 + uniform [0, roughness) (docs/MODEL.md D68)",
                          "below surface_tension.separation d_e (0.05 um): every particle still touches the substratum"));
  k.push_back(real_key<S>("init.jitter", unit::um, Range::between(0, 0.05),
                          [](S& s) -> double& { return s.init.jitter; }, "",
                          "every particle of the start moved by uniform [-jitter, jitter] in x and y, its own random stream: "
                          "breaks a packed start's exact symmetry (docs/MODEL.md D75)"));
  k.push_back(int_key<S>("init.frame", Range::at_least(-1), [](S& s) -> int& { return s.init.frame; }, "",
                         "h5md: frame index", "-1: last frame"));
  k.back().range.hi = std::numeric_limits<int>::max();

  k.push_back(choice_key<S>(
      "domain.kind", {"periodic", "open"}, [](const S& s) { return s.model.domain.periodic ? "periodic" : "open"; },
      [](S& s, const std::string& v) { s.model.domain.periodic = v == "periodic"; }, "2.3", "periodic square or open plane"));
  {
    SKey side = real_key<S>("domain.side", unit::um, Range::positive(), [](S& s) -> double& { return s.model.domain.side; },
                            "2.3", "side of the square", "at least 2 cell.length; exactly one of domain.side, domain.density");
    side.excludes = "domain.density";
    k.push_back(side);
    SKey rho = real_key<S>("domain.density", unit::per_cm2, Range::positive(),
                           [](S& s) -> double& { return s.model.domain.side; }, "2.3",
                           "cell density: side = sqrt(init.cells / density)",
                           "periodic only; exactly one of domain.side, domain.density");
    rho.excludes = "domain.side";
    rho.set = [](S& s, const KeyValue& v) { s.model.domain.side = std::sqrt(s.init.cells / std::get<double>(v)); };
    k.push_back(input_only(rho));
  }
  k.push_back(choice_key<S>(
      "model.rules", {"chapter2", "chapter3"}, [](const S& s) { return s.model.rules == Rules::Chapter3 ? "chapter3" : "chapter2"; },
      [](S& s, const std::string& v) { s.model.rules = v == "chapter3" ? Rules::Chapter3 : Rules::Chapter2; }, "3.2",
      "tangent and contact rules of Chapter 2 or 3"));

  k.push_back(string_choice("solver.integrator", {"dopri5", "rosenbrock"},
                            [](S& s) -> std::string& { return s.model.solver.integrator; }, "2.2 (dopri5)",
                            "integrator (docs/NUMERICS.md)"));
  k.push_back(string_choice("solver.jacobian", {"cells", "contacts", "full"},
                            [](S& s) -> std::string& { return s.model.solver.jacobian; }, "",
                            "rosenbrock's Jacobian: terms within cells, those plus each contact's stiffness on "
                            "its own cells (D74), or the whole rhs (docs/NUMERICS.md)"));
  k.push_back(real_key<S>("solver.atol", unit::metre, Range::positive(), [](S& s) -> double& { return s.model.solver.atol; },
                          "2.2", "absolute tolerance on positions"));
  k.push_back(real_key<S>("solver.max_step", unit::second, Range::at_least(0),
                          [](S& s) -> double& { return s.model.solver.max_step; }, "2.2", "largest step",
                          "0: W/(4 v_b)"));
  k.push_back(real_key<S>("solver.initial_step", unit::second, Range::positive(),
                          [](S& s) -> double& { return s.model.solver.initial_step; }, "", "first step"));
  k.push_back(real_key<S>("solver.min_step", unit::second, Range::positive(),
                          [](S& s) -> double& { return s.model.solver.min_step; }, "",
                          "a step below this is a numerical failure", "at most solver.initial_step"));

  // At most 1e6 min (~1.9 years simulated): a finite run; output.frame_interval bounds the frames.
  k.push_back(real_key<S>("output.duration", unit::minute, Range{0, 1e6, true, false},
                          [](S& s) -> double& { return s.output.duration; }, "", "simulated time"));
  k.push_back(real_key<S>("output.frame_interval", unit::minute, Range::positive(),
                          [](S& s) -> double& { return s.output.frame_interval; }, "", "simulated time between frames",
                          "at most output.duration, at least output.duration / " + format_number(kMaxFrames)));
  k.push_back(real_key<S>("output.fps", unit::none, Range{0, 120, true, false}, [](S& s) -> double& { return s.output.fps; },
                          "", "movie frames per second"));
  k.push_back(string_choice("output.colouring", {"plain", "speed", "strain", "cluster", "orientation"},
                            [](S& s) -> std::string& { return s.output.colouring; }, "", "what the cells' colour shows"));
  k.push_back(optional_real("output.speed_max", unit::um_per_min, Range::positive(),
                            [](S& s) -> double& { return s.output.speed_max; }, 0.0, "speed colouring: top of the colour bar"));
  k.back().note = "speed colouring: top of the colour bar (0 .. max); default: 2 v_b (8 um/min at v_b = 4 um/min)";
  k.push_back(int_key<S>("output.width", Range::between(16, 7680), [](S& s) -> int& { return s.output.width; }, "",
                         "movie width, pixels", "even"));
  k.push_back(int_key<S>("output.height", Range::between(16, 7680), [](S& s) -> int& { return s.output.height; }, "",
                         "movie height, pixels", "even"));
  k.push_back(text_key("output.title", "one line of text", "title line", [](S& s) -> std::string& { return s.output.title; }));
  k.push_back(string_choice("output.view", {"top", "perspective", "front"}, [](S& s) -> std::string& { return s.output.view; },
                            "", "the view (docs/RENDER.md)"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  k.push_back(optional_real("output.camera_x", unit::um, Range::any(), [](S& s) -> double& { return s.output.camera_x; }, nan,
                            "the view's centre x"));
  k.back().note = "the view's centre; default: the domain's";
  k.push_back(optional_real("output.camera_y", unit::um, Range::any(), [](S& s) -> double& { return s.output.camera_y; }, nan,
                            "the view's centre y"));
  k.back().note = "the view's centre; default: the domain's";
  k.push_back(optional_real("output.camera_extent", unit::um, Range::positive(),
                            [](S& s) -> double& { return s.output.camera_extent; }, 0.0, "side of the square shown"));
  k.back().note = "side of the square shown; default: the domain";
  k.push_back(real_key<S>("output.camera_elevation", unit::degree, Range::between(5, 90),
                          [](S& s) -> double& { return s.output.camera_elevation; }, "",
                          "perspective: the view's angle above the substrate", "perspective"));
  return k;
}

}  // namespace

const std::vector<SKey>& keys() {
  static const std::vector<SKey> all = [] {
    std::vector<SKey> k = core_keys();
    for (const ForceLaw* law : force_laws())
      for (const Key<ModelParams>& key : law->keys()) k.push_back(lift(key));
    return k;
  }();
  return all;
}

const SKey* find(std::string_view path) {
  for (const SKey& k : keys())
    if (path == k.path) return &k;
  return nullptr;
}

bool is_table_name(std::string_view name) {
  for (const SKey& k : keys()) {
    std::string_view p = k.path;
    auto dot = p.find('.');
    if (dot != std::string_view::npos && p.substr(0, dot) == name) return true;
  }
  return false;
}

std::string allowed(std::string_view path) {
  const SKey* k = find(path);
  return k ? allowed_text(*k) : "";
}

Scenario defaults() {
  Scenario s;
  s.init.cells = 500;                             // thesis 2.3: populations of 500 cells
  s.output.duration = 4 * units::hour;            // thesis 2.3: populations over 4 h
  s.output.frame_interval = 0.5 * units::minute;  // not in the thesis
  return s;
}

void finish(Scenario& s, const std::set<std::string>& given, const std::string& base_dir) {
  namespace fs = std::filesystem;
  DomainParams& d = s.model.domain;
  if (given.count("domain.density") && !d.periodic) throw KeyError("domain.density", "only for domain.kind = \"periodic\"");
  if (!given.count("domain.density") && !given.count("domain.side")) {
    d.side = std::sqrt(s.init.cells / (5e6 * units::per_cm2));  // thesis 2.3: 5e6 cm^-2 (100 um for 500 cells)
    if (!d.periodic) d.side = std::max(d.side, 2 * s.model.cell.L);
  }
  if (!s.init.file.empty()) {
    fs::path p(s.init.file);
    if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
    std::error_code ec;
    const fs::path abs = fs::absolute(p, ec);
    s.init.file = (ec ? p : abs).lexically_normal().string();
  }
  for (const ForceLaw* law : force_laws()) law->convert(s.model, given);
}

}  // namespace myxo::schema
