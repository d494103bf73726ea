// Work-precision outputs (myxo/precision.hpp, docs/NUMERICS.md): precision.csv,
// precision_runs.csv, precision.json, reading them back for a replot, the terminal table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "myxo/output.hpp"
#include "myxo/precision.hpp"
#include "precision_internal.hpp"

namespace myxo {

using precision_detail::kNaN;
using precision_detail::num;

namespace {

std::string below_text(int b) { return b < 0 ? "" : std::to_string(b); }

}  // namespace

void write_precision_csv(const PrecisionReport& r, const std::string& path) {
  std::ostringstream o;
  o << "role,integrator,atol_m,seeds,failed_seeds,wall_s,cpu_s,accepted_steps,rejected_steps,rhs_evaluations,"
       "w4_retries,horizon_s,pos_err_max_um,pos_err_rms_um,pos_err_max_norev_um,"
       "speed_over_vb_mean,speed_over_vb_ci95,speed_over_vb_err,speed_err_below_seed_spread,"
       "alignment_C_mean,alignment_C_ci95,alignment_C_err,alignment_err_below_seed_spread,"
       "clustered_fraction_mean,clustered_fraction_ci95,clustered_fraction_err,clustered_err_below_seed_spread,"
       "power_residual_rel,power_residual_rel_max,power_quadrature_rel,error\n";
  for (const PrecisionRow& w : r.rows) {
    o << (w.reference ? "reference" : "run") << "," << w.integrator << "," << num(w.atol) << "," << w.seeds << ","
      << w.failed << "," << num(w.wall_s) << "," << num(w.cpu_s) << "," << num(w.accepted) << "," << num(w.rejected)
      << "," << num(w.rhs) << "," << num(w.w4_retries) << "," << num(r.horizon) << "," << num(w.pos_err_max_um) << ","
      << num(w.pos_err_rms_um) << "," << num(w.pos_err_max_norev_um) << "," << num(w.speed.mean, 9) << ","
      << num(w.speed.ci95) << "," << num(w.speed_err) << "," << below_text(w.speed_below) << ","
      << num(w.alignment.mean, 9) << "," << num(w.alignment.ci95) << "," << num(w.alignment_err) << ","
      << below_text(w.alignment_below) << "," << num(w.clustered.mean, 9) << "," << num(w.clustered.ci95) << ","
      << num(w.clustered_err) << "," << below_text(w.clustered_below) << "," << num(w.power_rel) << ","
      << num(w.power_rel_max) << ","
      << num(w.power_quad_rel) << "," << output::csv_field(w.error) << "\n";
  }
  output::write_file_atomic(path, o.str());
}

void write_precision_runs_csv(const PrecisionReport& r, const std::string& path) {
  std::ostringstream o;
  o << "role,integrator,atol_m,seed,failed,wall_s,cpu_s,accepted_steps,rejected_steps,rhs_evaluations,reversals,"
       "w4_retries,pos_err_max_um,pos_err_rms_um,pos_err_max_norev_um,speed_over_vb,alignment_C,clustered_fraction,"
       "frames,"
       "engine_work_J,dissipated_J,energy_start_J,energy_end_J,power_residual_J,power_residual_rel,"
       "power_quadrature_rel,error\n";
  for (const PrecisionRun& w : r.runs) {
    const bool ok = !w.failed;
    o << (w.reference ? "reference" : "run") << "," << w.integrator << "," << num(w.atol) << "," << w.seed << ","
      << (w.failed ? 1 : 0) << "," << num(w.wall_s) << "," << num(w.cpu_s) << "," << w.accepted << "," << w.rejected
      << "," << w.rhs << "," << w.reversals << "," << w.w4_retries << "," << num(w.pos_err_max_um) << ","
      << num(w.pos_err_rms_um) << "," << num(w.pos_err_max_norev_um) << "," << num(ok ? w.speed_over_vb : kNaN, 9)
      << "," << num(ok ? w.alignment : kNaN, 9) << "," << num(ok ? w.clustered : kNaN, 9) << "," << w.frames << "," << num(ok ? w.power.engine_work : kNaN)
      << "," << num(ok ? w.power.dissipated : kNaN) << "," << num(ok ? w.power.energy_start : kNaN) << ","
      << num(ok ? w.power.energy_end : kNaN) << "," << num(ok ? w.power.residual() : kNaN) << ","
      << num(ok ? w.power.relative() : kNaN) << "," << num(ok ? w.power.quadrature_relative() : kNaN) << ","
      << output::csv_field(w.error) << "\n";
  }
  output::write_file_atomic(path, o.str());
}

void write_precision_meta(const PrecisionReport& r, const std::string& path) {
  const nlohmann::json j = {{"scenario", r.scenario},         {"cells", r.cells},
                            {"duration_s", r.duration},       {"frame_interval_s", r.frame_interval},
                            {"horizon_s", r.horizon},         {"deterministic", r.deterministic},
                            {"seeds", r.seeds},               {"reference_integrator", r.reference().integrator},
                            {"reference_atol_m", r.reference().atol}};
  output::write_file_atomic(path, j.dump(2) + "\n");
}

PrecisionReport read_precision(const std::string& dir) {
  const std::string meta_path = dir + "/precision.json", csv_path = dir + "/precision.csv";
  PrecisionReport r;
  try {
    std::ifstream in(meta_path);
    if (!in) throw std::runtime_error("cannot open");
    const nlohmann::json j = nlohmann::json::parse(in);
    r.scenario = j.at("scenario").get<std::string>();
    r.cells = j.at("cells").get<int>();
    r.duration = j.at("duration_s").get<double>();
    r.frame_interval = j.at("frame_interval_s").get<double>();
    r.horizon = j.at("horizon_s").get<double>();
    r.deterministic = j.at("deterministic").get<bool>();
    r.seeds = j.at("seeds").get<std::vector<uint64_t>>();
  } catch (const std::exception& e) {
    throw std::runtime_error(meta_path + ": " + e.what());
  }
  std::ifstream in(csv_path);
  if (!in) throw std::runtime_error(csv_path + ": cannot open");
  auto split = [](const std::string& line) {  // fields; the last (error) may be quoted with commas
    std::vector<std::string> out;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) {
        out.push_back(cell);
        cell.clear();
      } else
        cell += c;
    }
    out.push_back(cell);
    return out;
  };
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split(line);
  auto col = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw std::runtime_error(csv_path + ": no column " + name);
    return static_cast<size_t>(it - head.begin());
  };
  auto d = [](const std::string& x) { return x.empty() || x == "nan" ? kNaN : std::strtod(x.c_str(), nullptr); };
  auto below = [](const std::string& x) { return x.empty() ? -1 : std::atoi(x.c_str()); };
  // The clustered fraction came later: a precision.csv written before it replots without it.
  const bool has_clusters = std::find(head.begin(), head.end(), "clustered_fraction_mean") != head.end();
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line);
    if (f.size() != head.size()) throw std::runtime_error(csv_path + ": a row has " + std::to_string(f.size()) + " fields, the header " + std::to_string(head.size()));
    PrecisionRow w;
    w.reference = f[col("role")] == "reference";
    w.integrator = f[col("integrator")];
    w.atol = d(f[col("atol_m")]);
    w.seeds = std::atoi(f[col("seeds")].c_str());
    w.failed = std::atoi(f[col("failed_seeds")].c_str());
    w.wall_s = d(f[col("wall_s")]);
    w.cpu_s = d(f[col("cpu_s")]);
    w.accepted = d(f[col("accepted_steps")]);
    w.rejected = d(f[col("rejected_steps")]);
    w.rhs = d(f[col("rhs_evaluations")]);
    w.w4_retries = d(f[col("w4_retries")]);
    w.pos_err_max_um = d(f[col("pos_err_max_um")]);
    w.pos_err_rms_um = d(f[col("pos_err_rms_um")]);
    w.pos_err_max_norev_um = d(f[col("pos_err_max_norev_um")]);
    w.speed.mean = d(f[col("speed_over_vb_mean")]);
    w.speed.ci95 = d(f[col("speed_over_vb_ci95")]);
    w.speed_err = d(f[col("speed_over_vb_err")]);
    w.speed_below = below(f[col("speed_err_below_seed_spread")]);
    w.alignment.mean = d(f[col("alignment_C_mean")]);
    w.alignment.ci95 = d(f[col("alignment_C_ci95")]);
    w.alignment_err = d(f[col("alignment_C_err")]);
    w.alignment_below = below(f[col("alignment_err_below_seed_spread")]);
    w.clustered.mean = has_clusters ? d(f[col("clustered_fraction_mean")]) : kNaN;
    w.clustered.ci95 = has_clusters ? d(f[col("clustered_fraction_ci95")]) : kNaN;
    w.clustered_err = has_clusters ? d(f[col("clustered_fraction_err")]) : kNaN;
    w.clustered_below = has_clusters ? below(f[col("clustered_err_below_seed_spread")]) : -1;
    w.speed.n = w.alignment.n = w.clustered.n = w.seeds - w.failed;
    w.power_rel = d(f[col("power_residual_rel")]);
    w.power_rel_max = d(f[col("power_residual_rel_max")]);
    w.power_quad_rel = d(f[col("power_quadrature_rel")]);
    w.error = f[col("error")];
    r.rows.push_back(w);
  }
  if (r.rows.empty() || !r.rows.front().reference) throw std::runtime_error(csv_path + ": no reference row first");
  return r;
}

std::string precision_table(const PrecisionReport& r) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-10s %8s %9s %8s %8s %9s %10s %10s %-12s %-12s %-12s %9s\n", "integrator",
                "atol_m", "wall_s", "accepted", "rejected", "rhs", "pos_max_um", "pos_rms_um", "speed_err", "C_err",
                "cluster_err", "power_R");
  o << line;
  auto obs = [](double e, int below) {
    if (!std::isfinite(e)) return std::string("-");
    return num(e, 2) + (below == 1 ? " (<sd)" : "");
  };
  for (const PrecisionRow& w : r.rows) {
    if (w.failed == w.seeds) {
      std::snprintf(line, sizeof line, "%-10s %8.1e FAILED: %s\n", w.integrator.c_str(), w.atol, w.error.c_str());
      o << line;
      continue;
    }
    std::snprintf(line, sizeof line, "%-10s %8.1e %9.3f %8.0f %8.0f %9.0f %10.2e %10.2e %-12s %-12s %-12s %9.1e%s%s\n",
                  (w.reference ? "ref:" + w.integrator : w.integrator).c_str(), w.atol, w.wall_s, w.accepted,
                  w.rejected, w.rhs, w.pos_err_max_um, w.pos_err_rms_um, obs(w.speed_err, w.speed_below).c_str(),
                  obs(w.alignment_err, w.alignment_below).c_str(), obs(w.clustered_err, w.clustered_below).c_str(),
                  w.power_rel,
                  w.failed ? (" (" + std::to_string(w.failed) + " seeds failed)").c_str() : "",
                  w.w4_retries > 0 ? (" [" + num(w.w4_retries, 3) + " W/4 retries]").c_str() : "");
    o << line;
  }
  std::snprintf(line, sizeof line,
                "reference means over %zu seed%s: speed/v_b = %.5f +- %.2g, C = %.4f +- %.2g, clustered fraction = "
                "%.4f +- %.2g (95%%); '(<sd)': error within that spread\n",
                r.seeds.size(), r.seeds.size() == 1 ? "" : "s", r.reference().speed.mean, r.reference().speed.ci95,
                r.reference().alignment.mean, r.reference().alignment.ci95, r.reference().clustered.mean,
                r.reference().clustered.ci95);
  o << line;
  return o.str();
}

}  // namespace myxo
