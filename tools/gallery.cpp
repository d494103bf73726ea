// `myxo gallery`, part 1: what the page shows about each movie (docs/GALLERY.md): title and
// thesis section from the scenario file, the figure from a small table (the thesis's text names
// them), the parameters that differ from the scenario defaults, the run's numbers.
#include "myxo/gallery.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "myxo/output.hpp"
#include "myxo/produce.hpp"
#include "myxo/scenario.hpp"
#include "produce_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;

namespace {

// Figures the thesis's text names next to each movie ("Figure 2.3A, Movie 2.4").
const std::map<std::string, std::string>& figures() {
  static const std::map<std::string, std::string> f = {
      {"movie-2.2", "Fig 2.2"},         {"movie-2.4", "Fig 2.3A"},      {"movie-2.5", "Fig 2.3B"},
      {"movie-2.7", "Fig 2.5C, 2.A.3"}, {"movie-2.8", "Fig 2.A.5-C"},   {"movie-2.9", "Fig 2.7B"},
      {"movie-2.10", "Fig 2.7C"},       {"movie-3.1", "Fig 3.5"},       {"movie-3.2", "Fig 3.5"},
      {"movie-3.4", "Fig 3.8"},         {"movie-4.1", "Fig 4.1B"},      {"movie-4.2", "Fig 4.1C"},
      {"movie-4.3", "Fig 4.1D"},        {"movie-4.4", "Fig 4.1E"},      {"movie-4.7", "Fig 4.3B, 4.4A"},
      {"movie-4.8", "Fig 4.3C"}};
  return f;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream b;
  b << in.rdbuf();
  return b.str();
}

// "Section 2.3" from the scenario file's header comment ("Chapter 2, Section 2.3 ...").
std::string section_of(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  const std::regex re(R"(Section (\d+\.[0-9A-Z.]*\d))");
  std::smatch m;
  while (std::getline(in, line) && (line.empty() || line[0] == '#'))
    if (std::regex_search(line, m, re)) return m[1];
  return "";
}

void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      flatten(*sub, key + ".", out);
      continue;
    }
    std::ostringstream os;
    v.visit([&](const auto& x) { os << x; });
    out[key] = os.str();
  }
}

std::map<std::string, std::string> flat(const std::string& toml_text) {
  std::map<std::string, std::string> out;
  try {
    flatten(toml::parse(toml_text), "", out);
  } catch (const std::exception&) {
  }
  return out;
}

// Scenario key -> default, from the key tables the schema writes (`myxo keys`): rows
// "| `key` | unit | default | ...".
std::map<std::string, std::string> schema_defaults() {
  std::map<std::string, std::string> out;
  std::istringstream in(scenario_keys_markdown());
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cols;
    std::stringstream ls(line.substr(1));
    for (std::string c; std::getline(ls, c, '|');) cols.push_back(c);
    if (cols.size() < 3) continue;
    auto trim = [](std::string x) {
      const auto a = x.find_first_not_of(" `"), b = x.find_last_not_of(" `");
      return a == std::string::npos ? std::string() : x.substr(a, b - a + 1);
    };
    out[trim(cols[0])] = trim(cols[2]);
  }
  return out;
}

// A value as the page shows it: numbers with 6 digits, strings without quotes.
std::string shown(const std::string& v) {
  if (v.size() >= 2 && (v.front() == '\'' || v.front() == '"') && v.back() == v.front()) return v.substr(1, v.size() - 2);
  size_t used = 0;
  try {
    const double x = std::stod(v, &used);
    if (used == v.size()) return output::number(x, 6);
  } catch (const std::exception&) {
  }
  return v;
}

// The keys of the run (its scenario.toml, else the shipped file) that differ from the defaults.
std::vector<std::pair<std::string, std::string>> changed_keys(const fs::path& run_toml, const fs::path& shipped) {
  static const std::map<std::string, std::string> defaults = schema_defaults();
  std::string text = fs::exists(run_toml) ? read_text(run_toml) : std::string();
  if (text.empty()) {
    try {
      text = load_scenario(shipped.string()).resolved_toml;
    } catch (const std::exception&) {
    }
  }
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, raw] : flat(text)) {
    if (k == "description" || k == "output.title" || k == "threads") continue;
    const std::string v = shown(raw);
    const auto d = defaults.find(k);
    if (d == defaults.end() || d->second == "(not set)")
      out.emplace_back(k, v);
    else if (shown(d->second) != v)
      out.emplace_back(k, v + " (default " + shown(d->second) + ")");
  }
  return out;
}

}  // namespace

std::vector<GalleryEntry> gallery_entries(const std::string& dir) {
  std::vector<ProduceRow> rows = read_produce_table(dir);
  // Rate of this folder's runs: wall s per particle per simulated minute (median).
  std::vector<double> rates;
  for (const auto& r : rows)
    if (r.simulated_min > 0 && r.cells > 0 && r.particles > 0 && r.sim_wall_s > 0)
      rates.push_back(r.sim_wall_s / (r.simulated_min * r.cells * r.particles));
  std::sort(rates.begin(), rates.end());
  std::vector<std::string> names;
  for (const auto& r : rows) names.push_back(r.name);
  for (const auto& n : select_scenarios({"movie-*"}))
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  std::vector<GalleryEntry> out;
  for (const auto& name : names) {
    GalleryEntry e;
    e.name = name;
    e.chapter = produce_detail::chapter_of(name);
    const fs::path shipped = fs::path(scenarios_dir()) / (name + ".toml");
    e.section = section_of(shipped);
    const auto f = figures().find(name);
    e.figure = f == figures().end() ? "" : f->second;
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const ProduceRow& r) { return r.name == name; });
    int cells = 0;
    try {
      const Scenario s = load_scenario(shipped.string());
      cells = s.init.cells;
      e.title = s.description;
      e.duration_min = s.output.duration / 60;
      const double rate = rates.empty() ? size_model_rate(s.init.cells, s.model.cell.N, 2) / (s.init.cells * s.model.cell.N)
                                        : rates[rates.size() / 2];
      const int frames = static_cast<int>(s.output.duration / s.output.frame_interval + 1e-9) + 1;
      e.estimate_s = rate * s.init.cells * s.model.cell.N * e.duration_min + post_cost(frames, s.init.cells);
      e.integrator = s.model.solver.integrator;
      e.atol_m = s.model.solver.atol;
    } catch (const std::exception& ex) {
      e.title = name + " (scenario not readable: " + ex.what() + ")";
    }
    e.status = "not produced";
    if (row != rows.end()) {
      e.status = row->status;
      e.simulated_min = row->simulated_min;
      e.duration_min = row->duration_min;
      e.wall_s = row->wall_s;
      e.steps = row->steps;
      e.integrator = row->integrator;
      e.atol_m = row->atol_m;
      if (row->estimate_s > 0) e.estimate_s = row->estimate_s;
    }
    e.produced = fs::exists(fs::path(dir) / name / "movie.mp4");
    const auto ac = produce_detail::analysis_choice(e.chapter, row != rows.end() && row->cells > 0 ? row->cells : cells, e.duration_min);
    e.plot = name + "/analysis/" + ac.plot;
    e.plot_measure = ac.measure;
    if (e.produced && !fs::exists(fs::path(dir) / e.plot)) {  // e.g. a trajectory without velocities: no rotation plot
      e.plot = name + "/analysis/alignment.png";
      e.plot_measure = "alignment C over time";
    }
    e.changed = changed_keys(fs::path(dir) / name / "scenario.toml", shipped);
    out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [](const GalleryEntry& a, const GalleryEntry& b) {
    return (a.chapter == 0 ? 99 : a.chapter) < (b.chapter == 0 ? 99 : b.chapter);
  });
  return out;
}

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  return o;
}

int write_gallery(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::invalid_argument("gallery: " + dir + ": not a folder (give the --out of `myxo produce`)");
  const std::vector<GalleryEntry> e = gallery_entries(dir);
  output::write_file_atomic((fs::path(dir) / "index.html").string(), gallery_html(e));
  return static_cast<int>(std::count_if(e.begin(), e.end(), [](const GalleryEntry& x) { return x.produced; }));
}

}  // namespace myxo
