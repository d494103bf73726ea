// Parameter sweeps: spec -> runs (cartesian product x seeds) -> worker threads running
// run_scenario + analyze_trajectory -> table.csv and a plot. Resume: a run directory whose
// summary says "complete" and whose analysis matches the spec's analysis options is re-read;
// one whose summary says "failed" (the run became unstable) is reported failed, not run again.
#include "myxo/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <exception>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "myxo/analysis.hpp"
#include "myxo/analyze.hpp"
#include "myxo/h5md.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/scenario.hpp"

namespace myxo {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& problem,
                       const std::string& allowed = "") {
  std::string msg = origin + ": " + key + ": " + problem;
  if (!allowed.empty()) msg += "; allowed: " + allowed;
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  throw ScenarioError(msg);
}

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

// Display text of a value: a TOML string unquoted, anything else as given.
std::string display_text(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (auto s = t["v"].value<std::string>()) return *s;
  } catch (const toml::parse_error&) {
  }
  return text;
}

std::string strip_set_origin(std::string msg) {
  const std::string p = "--set: ";
  if (msg.rfind(p, 0) == 0) msg.erase(0, p.size());
  return msg;
}

std::string orientation_name(const std::string& o) {
  if (o == "pole") return "pole_to_pole";
  if (o == "leading") return "leading_segment";
  return "";
}

// User units of the scenario keys a sweep is likely to vary (docs/SCENARIOS.md); "" = none.
std::string unit_of(const std::string& key) {
  static const std::map<std::string, std::string> units = {
      {"cell.length", "um"},        {"cell.width", "um"},          {"cell.k_linear", "N/m"},
      {"cell.bending", "J*m"},      {"cell.k_angular", "N*m"},     {"cell.k_contact", "N/m"},
      {"cell.engine_force", "pN"},  {"cell.speed", "um/min"},      {"reversal.mean", "min"},
      {"reversal.sd", "min"},       {"domain.side", "um"},         {"domain.density", "cm^-2"},
      {"solver.atol", "m"},         {"solver.max_step", "s"},      {"solver.initial_step", "s"},
      {"solver.min_step", "s"},     {"init.square", "um"},         {"init.angle", "deg"},
      {"output.duration", "min"},   {"output.frame_interval", "min"}, {"init.cells", "cells"},
  };
  auto it = units.find(key);
  return it == units.end() ? "" : it->second;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

void write_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream b;
  b << in.rdbuf();
  return b.str();
}

// The scenario of one run: base + sets + axis values + seed, one thread.
Scenario run_scenario_of(const SweepSpec& spec, const std::vector<std::pair<std::string, std::string>>& values,
                         uint64_t seed) {
  Scenario s = load_scenario(spec.scenario);
  std::vector<std::string> a = spec.sets;
  for (const auto& [k, v] : values) a.push_back(k + "=" + v);
  a.push_back("seed=" + std::to_string(seed));
  apply_overrides(s, a);
  s.threads = 1;
  return s;
}

// One expanded run with the axis value texts (for overrides) next to the row.
struct Job {
  SweepRow row;
  std::vector<std::pair<std::string, std::string>> values;  // key -> TOML value text
};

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

// ---------------------------------------------------------------- one run ---

// Fills the measures of a finished run from its files. The same code for fresh and skipped runs,
// so both give identical numbers.
void read_measures(SweepRow& row, const fs::path& dir, const std::string& orientation) {
  const nlohmann::json a = nlohmann::json::parse(read_text(dir / "analysis" / "analysis.json"));
  auto get = [&](const char* k) { return a.contains(k) && a[k].is_number() ? a[k].get<double>() : kNaN; };
  row.mean_alignment = get("mean_alignment");
  row.mean_speed_over_vb = get("mean_speed_over_vb");
  row.mean_max_cluster_size = get("mean_max_cluster_size");
  const nlohmann::json s = nlohmann::json::parse(read_text(dir / "summary.json"));
  row.wall_s = s.at("timing").at("wall_s").get<double>();
  const TrajectoryReader r((dir / "trajectory.h5").string());
  row.final_alignment = analysis::alignment(r.read(-1), orientation == "leading"
                                                            ? analysis::Orientation::LeadingSegment
                                                            : analysis::Orientation::PoleToPole);
}

// summary.json's status ("running", "complete", "failed") and error message; "" when unreadable.
std::pair<std::string, std::string> summary_status(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "summary.json", ec)) return {};
  try {
    const nlohmann::json s = nlohmann::json::parse(read_text(dir / "summary.json"));
    return {s.value("status", ""), s.value("error", "")};
  } catch (const std::exception&) {
    return {};
  }
}

std::string failed_status(std::string msg) {
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  return "failed: " + msg;
}

void mark_failed(SweepRow& r, const std::string& msg) {
  r.status = failed_status(msg);
  r.final_alignment = r.mean_alignment = r.mean_speed_over_vb = r.mean_max_cluster_size = r.wall_s = kNaN;
}

// True when analysis/analysis.json parses and was made with the spec's skip and orientation.
bool analysis_current(const fs::path& dir, const SweepSpec& spec) {
  std::error_code ec;
  const fs::path p = dir / "analysis" / "analysis.json";
  if (!fs::exists(p, ec)) return false;
  try {
    const nlohmann::json a = nlohmann::json::parse(read_text(p));
    const nlohmann::json& o = a.at("options");
    return o.at("orientation").get<std::string>() == orientation_name(spec.orientation) &&
           std::abs(o.at("skip_s").get<double>() - spec.skip_min * 60) <= 1e-9 * (1 + spec.skip_min * 60);
  } catch (const std::exception&) {
    return false;
  }
}

void run_one(const SweepSpec& spec, Job& job) {
  SweepRow& row = job.row;
  const fs::path dir = row.dir;
  const Scenario s = run_scenario_of(spec, job.values, row.seed);
  fs::create_directories(dir);
  const fs::path traj = dir / "trajectory.h5";
  std::error_code ec;

  // What is on disk: a trajectory of this very scenario, complete or with a checkpoint?
  bool complete = false, resume = false, failed = false;
  std::string error;
  if (fs::exists(traj, ec)) {
    std::string stored;
    bool checkpoint = false;
    int frames = 0;
    bool readable = true, at_end = false;
    try {
      const TrajectoryReader r(traj.string());
      stored = r.meta().scenario_text;
      checkpoint = r.has_checkpoint();
      frames = r.frames();
      // Every frame written but the summary not "complete" (killed in between): run_scenario
      // would resume with nothing left to do and never mark the summary, so start again.
      at_end = frames > 0 && r.times().back() >= s.output.duration * (1 - 1e-12);
    } catch (const std::exception&) {
      readable = false;  // e.g. killed while the file was created: start again
    }
    if (readable && stored != s.resolved_toml)
      throw std::runtime_error(traj.string() +
                               ": was written by a different scenario (changed base scenario or set?); delete "
                               "the run directory or use another output directory");
    const auto [status, message] = readable ? summary_status(dir) : std::pair<std::string, std::string>{};
    complete = frames > 0 && status == "complete";
    failed = status == "failed";  // unstable: would fail again the same way (same scenario and seed)
    error = message.empty() ? "summary.json: status \"failed\"" : message;
    resume = readable && !complete && !failed && checkpoint && !at_end;
    if (!complete && !failed && !resume) {
      fs::remove(traj, ec);
      fs::remove(dir / "summary.json", ec);
    }
  }

  if (failed) {  // finished with a failure: kept, not run again until its directory is deleted
    mark_failed(row, error);
    row.skipped = true;
    return;
  }
  if (complete && analysis_current(dir, spec)) {
    read_measures(row, dir, spec.orientation);
    row.skipped = true;
    row.status = "complete";
    return;
  }
  if (!complete) {
    fs::remove_all(dir / "analysis", ec);  // analysis of an older, unfinished trajectory
    write_atomic(dir / "scenario.toml", s.resolved_toml + "\n");
    RunOptions opt;
    opt.trajectory = traj.string();
    opt.summary = (dir / "summary.json").string();
    opt.resume = resume;
    opt.needs.velocity = true;  // for the mean speed
    run_scenario(s, opt);
  }
  analysis::AnalyzeOptions ao;
  ao.orientation = spec.orientation == "leading" ? analysis::Orientation::LeadingSegment
                                                 : analysis::Orientation::PoleToPole;
  ao.skip_s = spec.skip_min * 60;
  ao.out_dir = (dir / "analysis").string();
  ao.plots = false;
  ao.v_b = s.model.cell.v_b;
  fs::create_directories(ao.out_dir);
  analysis::analyze_trajectory(traj.string(), ao);
  read_measures(row, dir, spec.orientation);
  row.status = "complete";
}

// ------------------------------------------------------------ table, plot ---

std::string table_text(const SweepSpec& spec, const std::vector<Job>& jobs) {
  std::string t = sweep_table_header(spec) + "\n";
  for (const Job& j : jobs) {
    const SweepRow& r = j.row;
    t += csv_field(fs::path(r.dir).filename().string());
    for (const auto& [k, v] : spec.axes) t += "," + csv_field(r.params.at(k));
    t += "," + std::to_string(r.seed) + "," + num(r.final_alignment) + "," + num(r.mean_alignment) + "," +
         num(r.mean_speed_over_vb) + "," + num(r.mean_max_cluster_size) + "," + num(r.wall_s) + "," +
         (r.skipped ? "true" : "false") + "," + csv_field(r.status) + "\n";
  }
  return t;
}

bool numeric(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}

std::string gp_quote(std::string s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void plot(const SweepSpec& spec, const std::vector<Job>& jobs, const fs::path& out_dir) {
  if (spec.axes.empty()) return;
  const std::string& axis = spec.axes[0].first;
  std::vector<double> xs;
  for (const std::string& v : spec.axes[0].second) {
    double x;
    if (!numeric(display_text(v), x)) return;  // not numeric: no plot
    xs.push_back(x);
  }
  // Series: one per combination of the other axes, in spec order.
  std::vector<std::string> labels;
  std::map<std::string, std::map<double, std::vector<double>>> data;  // label -> x -> final alignments
  for (const Job& j : jobs) {
    std::string label;
    for (size_t a = 1; a < spec.axes.size(); ++a)
      label += (label.empty() ? "" : ", ") + spec.axes[a].first + " = " + j.row.params.at(spec.axes[a].first);
    if (label.empty()) label = "final alignment";
    if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    double x;
    if (j.row.status == "complete" && std::isfinite(j.row.final_alignment) && numeric(j.row.params.at(axis), x))
      data[label][x].push_back(j.row.final_alignment);
  }
  if (data.empty()) return;  // no finished run: nothing to draw
  const std::string stem = axis;  // e.g. cell.bending
  std::ostringstream dat;
  dat << "# " << axis << " final_alignment_mean final_alignment_min final_alignment_max seeds\n";
  for (size_t i = 0; i < labels.size(); ++i) {
    dat << "# " << labels[i] << "\n";
    for (const auto& [x, v] : data[labels[i]]) {
      double sum = 0;
      for (double y : v) sum += y;
      dat << num(x) << " " << num(sum / v.size()) << " " << num(*std::min_element(v.begin(), v.end())) << " "
          << num(*std::max_element(v.begin(), v.end())) << " " << v.size() << "\n";
    }
    if (data[labels[i]].empty()) dat << "nan nan nan nan 0\n";  // keep the index numbering
    dat << "\n\n";
  }
  const fs::path dat_path = out_dir / (stem + ".dat"), png = out_dir / (stem + ".png"),
                 gp = out_dir / (stem + ".png.gp"), log = out_dir / (stem + ".png.log");
  write_atomic(dat_path, dat.str());
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "myxo sweep: note: gnuplot not found on PATH; %s not drawn (data in %s)\n",
                 png.string().c_str(), dat_path.string().c_str());
    return;
  }
  const double lo = *std::min_element(xs.begin(), xs.end()), hi = *std::max_element(xs.begin(), xs.end());
  const std::string unit = unit_of(axis);
  std::ostringstream g;
  g << "set terminal png size 900,600\n"
    << "set output " << gp_quote(png.string()) << "\n"
    << "set xlabel " << gp_quote(axis + (unit.empty() ? "" : " (" + unit + ")")) << "\n"
    << "set ylabel " << gp_quote("final alignment C (mean over seeds, min/max bars)") << "\n"
    << "set yrange [-1:1]\nset key outside bottom center horizontal\nset grid\n"
    << "set offsets graph 0.05, graph 0.05, 0, 0\n";
  if (lo > 0 && hi / lo >= 10) g << "set logscale x\nset format x \"%.1e\"\n";
  g << "plot ";
  for (size_t i = 0; i < labels.size(); ++i)
    g << (i ? ", \\\n     " : "") << gp_quote(dat_path.string()) << " index " << i
      << " using 1:2:3:4 with yerrorlines pointtype 7 title " << gp_quote(labels[i]);
  g << "\n";
  write_atomic(gp, g.str());
  const std::string cmd = "gnuplot " + gp_quote(gp.string()) + " > " + gp_quote(log.string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "myxo sweep: note: gnuplot failed, see %s\n", log.string().c_str());
}

}  // namespace

// ------------------------------------------------------------------- spec ---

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
  for (Job& j : expand_jobs(spec, out_dir)) rows.push_back(std::move(j.row));
  return rows;
}

std::string sweep_table_header(const SweepSpec& spec) {
  std::string h = "run";
  for (const auto& [k, v] : spec.axes) {
    const std::string u = unit_of(k);
    h += "," + csv_field(k + (u.empty() ? "" : "[" + u + "]"));
  }
  return h + ",seed,final_alignment[1],mean_alignment[1],mean_speed_over_vb[1],mean_max_cluster_size[cells],"
             "wall[s],skipped,status";
}

void check_sweep(const SweepSpec& spec, const std::string& origin) {
  if (spec.scenario.empty()) fail(origin, "scenario", "missing", "a scenario file or shipped name");
  if (orientation_name(spec.orientation).empty())
    fail(origin, "orientation", "'" + spec.orientation + "' is not allowed", "pole, leading");
  if (!(spec.skip_min >= 0) || !std::isfinite(spec.skip_min))
    fail(origin, "skip", num(spec.skip_min) + " is out of range", ">= 0 min");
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
      if (!seen.insert(display_text(v)).second) fail(origin, "axes." + k, "duplicate value " + v, "distinct values");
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
  static const char* allowed = "scenario, seeds, set, skip, orientation, parallel, axes";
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

// -------------------------------------------------------------------- run ---

std::vector<SweepRow> run_sweep(const SweepSpec& spec, const std::string& out_dir,
                                std::function<void(const SweepRow&)> on_done) {
  check_sweep(spec);
  std::vector<Job> jobs = expand_jobs(spec, out_dir);
  {  // distinct directories (sanitising could in principle merge two names)
    std::set<std::string> dirs;
    for (const Job& j : jobs)
      if (!dirs.insert(j.row.dir).second) throw ScenarioError("<sweep>: two runs map to the directory " + j.row.dir);
  }
  fs::create_directories(out_dir);
  const fs::path table = fs::path(out_dir) / "table.csv";
  std::mutex mu;
  write_atomic(table, table_text(spec, jobs));

  unsigned hw = std::thread::hardware_concurrency();
  size_t workers = spec.parallel > 0 ? static_cast<size_t>(spec.parallel) : (hw ? hw : 1);
  workers = std::max<size_t>(1, std::min(workers, jobs.size()));
  std::atomic<size_t> next{0};
  std::exception_ptr callback_error;  // on_done threw: stop handing out runs, rethrow after join
  auto work = [&] {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      Job job = jobs[i];  // a private copy: table_text reads jobs under mu meanwhile
      try {
        run_one(spec, job);
      } catch (const std::exception& e) {
        mark_failed(job.row, e.what());
        job.row.skipped = false;
      }
      std::lock_guard<std::mutex> lock(mu);
      jobs[i].row = job.row;
      try {
        write_atomic(table, table_text(spec, jobs));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "myxo sweep: %s\n", e.what());
      }
      if (on_done && !callback_error) {
        try {
          on_done(jobs[i].row);
        } catch (...) {
          callback_error = std::current_exception();
          next = jobs.size();
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();

  write_atomic(table, table_text(spec, jobs));
  plot(spec, jobs, out_dir);
  std::vector<SweepRow> rows;
  for (Job& j : jobs) rows.push_back(std::move(j.row));
  if (callback_error) std::rethrow_exception(callback_error);
  return rows;
}

}  // namespace myxo
