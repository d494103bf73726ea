// Work-precision of the integrators on a scenario (myxo/precision.hpp, docs/NUMERICS.md).
#include "myxo/precision.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "myxo/analysis.hpp"
#include "myxo/analyze.hpp"
#include "myxo/integrator.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/simulation.hpp"

namespace myxo {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Two-sided 95% quantile of Student's t with dof degrees of freedom.
double t975(int dof) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return kNaN;
  if (dof <= 30) return table[dof - 1];
  return 1.96 + 2.4 / dof;  // within 0.3% of the exact quantile above 30
}

EnsembleStat ensemble(const std::vector<double>& v, bool deterministic) {
  EnsembleStat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) {
    s.mean = s.ci95 = kNaN;
    return s;
  }
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  if (s.n == 1) {
    s.ci95 = deterministic ? 0.0 : kNaN;
    return s;
  }
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.ci95 = t975(s.n - 1) * std::sqrt(ss / (s.n - 1)) / std::sqrt(static_cast<double>(s.n));
  return s;
}

struct Snapshot {
  Positions r;
  std::vector<double> t_last_reversal;
};

void position_error(PrecisionRun& run, const Snapshot& a, const Snapshot& ref, int N, double box) {
  run.pos_err_max_um = run.pos_err_max_norev_um = run.pos_err_sumsq_um2 = 0;
  run.particles = static_cast<int>(ref.r.rows());
  for (Eigen::Index p = 0; p < ref.r.rows(); ++p) {
    Eigen::Vector2d d = a.r.row(p) - ref.r.row(p);
    if (box > 0)
      for (int k = 0; k < 2; ++k) d[k] -= box * std::round(d[k] / box);  // minimum image
    const double e = d.norm() * 1e6;
    const size_t c = static_cast<size_t>(p / N);
    run.pos_err_max_um = std::max(run.pos_err_max_um, e);
    // t_LR <= 0: the cell has not reversed yet (initial phases are negative, docs/MODEL.md D9)
    if (a.t_last_reversal[c] <= 0 && ref.t_last_reversal[c] <= 0)
      run.pos_err_max_norev_um = std::max(run.pos_err_max_norev_um, e);
    run.pos_err_sumsq_um2 += e * e;
  }
  run.pos_err_rms_um = std::sqrt(run.pos_err_sumsq_um2 / std::max(1, run.particles));
}

// One run: the scenario's frame times (t = 0, every frame_interval, the duration) and the horizon,
// each a stop of advance_to, with sync_point at the frames as in `myxo run`.
PrecisionRun run_one(const Scenario& base, uint64_t seed, const std::string& integrator, double atol, int threads,
                     double horizon, Snapshot& at_horizon) {
  PrecisionRun run;
  run.integrator = integrator;
  run.atol = atol;
  run.seed = seed;
  Scenario s = base;
  s.seed = seed;
  ModelParams m = resolve_model(s);
  m.solver.integrator = integrator;
  m.solver.atol = atol;
  Simulation sim(m, initial_population(s, m), s.seed, threads);
  PowerBalance balance(m);
  double hook_cpu = 0;
  sim.set_step_hook([&](const StepView& v) {
    const double c0 = cpu_now();
    balance.on_step(v);
    hook_cpu += cpu_now() - c0;
  });
  const double interval = s.output.frame_interval, duration = s.output.duration;
  std::vector<double> stops;
  for (long k = 0;; ++k) {
    const double t = k * interval;
    if (t > duration * (1 + 1e-12)) break;
    stops.push_back(t);
  }
  if (stops.back() < duration * (1 - 1e-12)) stops.push_back(duration);
  const size_t frames = stops.size();
  stops.push_back(horizon);
  std::vector<size_t> order(stops.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return stops[a] < stops[b]; });
  double speed_sum = 0, align_sum = 0, cpu = 0;
  const double v_b = m.cell.v_b;
  try {
    for (size_t i : order) {
      const double c0 = cpu_now(), h0 = hook_cpu;
      sim.advance_to(stops[i]);
      cpu += cpu_now() - c0 - (hook_cpu - h0);
      if (i < frames) {
        sim.sync_point();
        const Frame f = sim.frame(true);
        speed_sum += analysis::mean_speed(f) / v_b;
        align_sum += analysis::alignment(f);
        ++run.frames;
      } else {
        at_horizon.r = sim.population().r;
        at_horizon.t_last_reversal = sim.population().t_last_reversal;
      }
    }
  } catch (const IntegrationError& e) {
    run.failed = true;
    run.error = e.what();
  }
  const RunStats st = sim.stats();
  run.wall_s = st.wall_seconds;
  run.cpu_s = cpu;
  run.accepted = st.accepted;
  run.rejected = st.rejected;
  run.rhs = st.rhs_evaluations;
  run.reversals = st.reversals;
  run.w4_retries = sim.displacement_limited_steps();
  if (run.failed) return run;
  run.speed_over_vb = speed_sum / run.frames;
  run.alignment = sim.population().cells() >= 2 ? align_sum / run.frames : kNaN;  // C needs two cells
  run.power = balance.result();
  return run;
}

PrecisionRow aggregate(const std::vector<const PrecisionRun*>& runs, bool deterministic) {
  PrecisionRow row;
  row.reference = runs.front()->reference;
  row.integrator = runs.front()->integrator;
  row.atol = runs.front()->atol;
  row.seeds = static_cast<int>(runs.size());
  std::vector<double> speed, align;
  double sumsq = 0;
  long particles = 0;
  int ok = 0;
  for (const PrecisionRun* r : runs) {
    if (r->failed) {
      if (row.failed++ == 0) row.error = r->error;
      continue;
    }
    ++ok;
    row.wall_s += r->wall_s;
    row.cpu_s += r->cpu_s;
    row.accepted += r->accepted;
    row.rejected += r->rejected;
    row.rhs += r->rhs;
    row.w4_retries += r->w4_retries;
    row.pos_err_max_um = std::max(row.pos_err_max_um, r->pos_err_max_um);
    row.pos_err_max_norev_um = std::max(row.pos_err_max_norev_um, r->pos_err_max_norev_um);
    sumsq += r->pos_err_sumsq_um2;
    particles += r->particles;
    speed.push_back(r->speed_over_vb);
    if (std::isfinite(r->alignment)) align.push_back(r->alignment);
    const double rel = std::abs(r->power.relative());
    row.power_rel += rel;
    row.power_rel_max = std::max(row.power_rel_max, rel);
    row.power_quad_rel = std::max(row.power_quad_rel, r->power.quadrature_relative());
  }
  if (ok == 0) {
    row.wall_s = row.cpu_s = row.accepted = row.rejected = row.rhs = row.w4_retries = kNaN;
    row.pos_err_max_um = row.pos_err_rms_um = row.pos_err_max_norev_um = kNaN;
    row.power_rel = row.power_rel_max = row.power_quad_rel = kNaN;
  } else {
    for (double* x : {&row.wall_s, &row.cpu_s, &row.accepted, &row.rejected, &row.rhs, &row.w4_retries,
                      &row.power_rel})
      *x /= ok;
    row.pos_err_rms_um = std::sqrt(sumsq / std::max(1L, particles));
  }
  if (row.reference) row.pos_err_max_um = row.pos_err_rms_um = row.pos_err_max_norev_um = kNaN;
  row.speed = ensemble(speed, deterministic);
  row.alignment = ensemble(align, deterministic);
  return row;
}

void compare(PrecisionRow& row, const PrecisionRow& ref) {
  auto err = [](const EnsembleStat& a, const EnsembleStat& r, double& e, int& below) {
    e = a.n > 0 && r.n > 0 ? std::abs(a.mean - r.mean) : kNaN;
    below = std::isfinite(e) && std::isfinite(r.ci95) ? (e <= r.ci95 ? 1 : 0) : -1;
  };
  err(row.speed, ref.speed, row.speed_err, row.speed_below);
  err(row.alignment, ref.alignment, row.alignment_err, row.alignment_below);
  if (row.reference) {
    row.speed_err = row.alignment_err = kNaN;
    row.speed_below = row.alignment_below = -1;
  }
}

std::string num(double v, int precision = 6) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string below_text(int b) { return b < 0 ? "" : std::to_string(b); }

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

bool scenario_uses_seed(const Scenario& s) {
  if (s.model.reversal.enabled) return true;
  switch (s.init.kind) {
    case InitKind::Straight:
    case InitKind::H5md:
    case InitKind::Csv:
      return false;
    default:
      return true;
  }
}

void validate_precision_options(const Scenario& s, const PrecisionOptions& o) {
  if (o.integrators.empty()) throw std::invalid_argument("precision: no integrators given");
  if (o.atols.empty()) throw std::invalid_argument("precision: no tolerances given");
  for (double a : o.atols)
    if (!(a > 0)) throw std::invalid_argument("precision: tolerance " + num(a) + " m is not > 0");
  if (!(o.reference_atol > 0)) throw std::invalid_argument("precision: reference tolerance must be > 0");
  if (o.seeds < 1) throw std::invalid_argument("precision: seeds must be >= 1");
  if (o.threads < 1) throw std::invalid_argument("precision: threads must be >= 1");
  if (!(o.horizon > 0) || o.horizon > s.output.duration * (1 + 1e-12))
    throw std::invalid_argument("precision: horizon " + num(o.horizon) + " s must be in (0, output.duration = " +
                                num(s.output.duration) + " s]");
  {
    SolverParams probe = s.model.solver;
    for (const std::string& name : o.integrators) {
      probe.integrator = name;
      make_integrator(probe, 1.0);  // throws std::invalid_argument for an unknown name
    }
    probe.integrator = o.reference_integrator;
    make_integrator(probe, 1.0);
  }
}

PrecisionReport run_precision(const Scenario& s, const PrecisionOptions& o,
                              const std::function<void(const PrecisionRun&, int, int)>& on_run) {
  validate_precision_options(s, o);
  PrecisionReport rep;
  rep.scenario = s.name;
  rep.duration = s.output.duration;
  rep.frame_interval = s.output.frame_interval;
  rep.horizon = o.horizon;
  rep.deterministic = !scenario_uses_seed(s);
  const int seeds = rep.deterministic ? 1 : o.seeds;
  for (int k = 0; k < seeds; ++k) rep.seeds.push_back(s.seed + static_cast<uint64_t>(k));
  const int total = seeds * (1 + static_cast<int>(o.integrators.size() * o.atols.size()));
  int done = 0;
  const double box = s.model.domain.periodic ? s.model.domain.side : 0.0;
  for (uint64_t seed : rep.seeds) {
    Snapshot ref_snap;
    PrecisionRun ref = run_one(s, seed, o.reference_integrator, o.reference_atol, o.threads, o.horizon, ref_snap);
    ref.reference = true;
    if (ref.failed) throw std::runtime_error("precision: the reference run (seed " + std::to_string(seed) + ") failed: " + ref.error);
    ref.pos_err_max_um = ref.pos_err_rms_um = ref.pos_err_max_norev_um = kNaN;
    rep.cells = static_cast<int>(ref_snap.r.rows() / s.model.cell.N);
    rep.runs.push_back(ref);
    if (on_run) on_run(rep.runs.back(), ++done, total);
    for (const std::string& integ : o.integrators)
      for (double atol : o.atols) {
        Snapshot snap;
        PrecisionRun run = run_one(s, seed, integ, atol, o.threads, o.horizon, snap);
        if (run.failed)
          run.pos_err_max_um = run.pos_err_rms_um = run.pos_err_max_norev_um = kNaN;
        else
          position_error(run, snap, ref_snap, s.model.cell.N, box);
        rep.runs.push_back(run);
        if (on_run) on_run(rep.runs.back(), ++done, total);
      }
  }
  // Aggregate: the reference first, then integrators x atols in the order given.
  std::vector<const PrecisionRun*> group;
  for (const PrecisionRun& r : rep.runs)
    if (r.reference) group.push_back(&r);
  rep.rows.push_back(aggregate(group, rep.deterministic));
  for (const std::string& integ : o.integrators)
    for (double atol : o.atols) {
      group.clear();
      for (const PrecisionRun& r : rep.runs)
        if (!r.reference && r.integrator == integ && r.atol == atol) group.push_back(&r);
      rep.rows.push_back(aggregate(group, rep.deterministic));
    }
  const PrecisionRow ref_row = rep.rows.front();
  for (PrecisionRow& row : rep.rows) compare(row, ref_row);
  return rep;
}

void write_precision_csv(const PrecisionReport& r, const std::string& path) {
  std::ostringstream o;
  o << "role,integrator,atol_m,seeds,failed_seeds,wall_s,cpu_s,accepted_steps,rejected_steps,rhs_evaluations,"
       "w4_retries,horizon_s,pos_err_max_um,pos_err_rms_um,pos_err_max_norev_um,"
       "speed_over_vb_mean,speed_over_vb_ci95,speed_over_vb_err,speed_err_below_seed_spread,"
       "alignment_C_mean,alignment_C_ci95,alignment_C_err,alignment_err_below_seed_spread,"
       "power_residual_rel,power_residual_rel_max,power_quadrature_rel,error\n";
  for (const PrecisionRow& w : r.rows) {
    o << (w.reference ? "reference" : "run") << "," << w.integrator << "," << num(w.atol) << "," << w.seeds << ","
      << w.failed << "," << num(w.wall_s) << "," << num(w.cpu_s) << "," << num(w.accepted) << "," << num(w.rejected)
      << "," << num(w.rhs) << "," << num(w.w4_retries) << "," << num(r.horizon) << "," << num(w.pos_err_max_um) << ","
      << num(w.pos_err_rms_um) << "," << num(w.pos_err_max_norev_um) << "," << num(w.speed.mean, 9) << ","
      << num(w.speed.ci95) << "," << num(w.speed_err) << "," << below_text(w.speed_below) << ","
      << num(w.alignment.mean, 9) << "," << num(w.alignment.ci95) << "," << num(w.alignment_err) << ","
      << below_text(w.alignment_below) << "," << num(w.power_rel) << "," << num(w.power_rel_max) << ","
      << num(w.power_quad_rel) << "," << csv_text(w.error) << "\n";
  }
  write_file(path, o.str());
}

void write_precision_runs_csv(const PrecisionReport& r, const std::string& path) {
  std::ostringstream o;
  o << "role,integrator,atol_m,seed,failed,wall_s,cpu_s,accepted_steps,rejected_steps,rhs_evaluations,reversals,"
       "w4_retries,pos_err_max_um,pos_err_rms_um,pos_err_max_norev_um,speed_over_vb,alignment_C,frames,"
       "engine_work_J,dissipated_J,energy_start_J,energy_end_J,power_residual_J,power_residual_rel,"
       "power_quadrature_rel,error\n";
  for (const PrecisionRun& w : r.runs) {
    const bool ok = !w.failed;
    o << (w.reference ? "reference" : "run") << "," << w.integrator << "," << num(w.atol) << "," << w.seed << ","
      << (w.failed ? 1 : 0) << "," << num(w.wall_s) << "," << num(w.cpu_s) << "," << w.accepted << "," << w.rejected
      << "," << w.rhs << "," << w.reversals << "," << w.w4_retries << "," << num(w.pos_err_max_um) << ","
      << num(w.pos_err_rms_um) << "," << num(w.pos_err_max_norev_um) << "," << num(ok ? w.speed_over_vb : kNaN, 9)
      << "," << num(ok ? w.alignment : kNaN, 9) << "," << w.frames << "," << num(ok ? w.power.engine_work : kNaN)
      << "," << num(ok ? w.power.dissipated : kNaN) << "," << num(ok ? w.power.energy_start : kNaN) << ","
      << num(ok ? w.power.energy_end : kNaN) << "," << num(ok ? w.power.residual() : kNaN) << ","
      << num(ok ? w.power.relative() : kNaN) << "," << num(ok ? w.power.quadrature_relative() : kNaN) << ","
      << csv_text(w.error) << "\n";
  }
  write_file(path, o.str());
}

void write_precision_meta(const PrecisionReport& r, const std::string& path) {
  const nlohmann::json j = {{"scenario", r.scenario},         {"cells", r.cells},
                            {"duration_s", r.duration},       {"frame_interval_s", r.frame_interval},
                            {"horizon_s", r.horizon},         {"deterministic", r.deterministic},
                            {"seeds", r.seeds},               {"reference_integrator", r.reference().integrator},
                            {"reference_atol_m", r.reference().atol}};
  write_file(path, j.dump(2) + "\n");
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
    w.speed.n = w.alignment.n = w.seeds - w.failed;
    w.power_rel = d(f[col("power_residual_rel")]);
    w.power_rel_max = d(f[col("power_residual_rel_max")]);
    w.power_quad_rel = d(f[col("power_quadrature_rel")]);
    w.error = f[col("error")];
    r.rows.push_back(w);
  }
  if (r.rows.empty() || !r.rows.front().reference) throw std::runtime_error(csv_path + ": no reference row first");
  return r;
}

void plot_precision(const PrecisionReport& r, const std::string& png_path) {
  // Data: one gnuplot index block per integrator, in the order of first appearance.
  std::vector<std::string> integrators;
  for (const PrecisionRow& w : r.rows)
    if (!w.reference && std::find(integrators.begin(), integrators.end(), w.integrator) == integrators.end())
      integrators.push_back(w.integrator);
  const PrecisionRow& ref = r.reference();
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  // Which panels have anything to draw on a log scale.
  bool has[4] = {false, false, false, false};
  bool norev = false;  // some cells reversed before the horizon: show the error without them too
  std::ostringstream dat;
  dat << "# wall_s pos_err_max_um speed_err_below speed_err_above C_err_below C_err_above power_rel "
         "power_quad_rel atol_m pos_err_rms_um speed_err C_err pos_err_max_norev_um\n";
  for (const std::string& integ : integrators) {
    dat << "# " << integ << "\n";
    std::vector<const PrecisionRow*> rows;
    for (const PrecisionRow& w : r.rows)
      if (!w.reference && w.integrator == integ && w.failed < w.seeds) rows.push_back(&w);
    std::sort(rows.begin(), rows.end(), [](auto* a, auto* b) { return a->atol > b->atol; });
    for (const PrecisionRow* w : rows) {
      if (!positive(w->wall_s)) continue;
      has[0] |= positive(w->pos_err_max_um);
      has[1] |= positive(w->speed_err);
      has[2] |= positive(w->alignment_err);
      has[3] |= positive(w->power_rel);
      auto split = [&](double e, int below, bool want_below) {
        return num(below == (want_below ? 1 : 0) || (!want_below && below < 0) ? e : kNaN);
      };
      dat << num(w->wall_s) << " " << num(w->pos_err_max_um) << " " << split(w->speed_err, w->speed_below, true) << " "
          << split(w->speed_err, w->speed_below, false) << " " << split(w->alignment_err, w->alignment_below, true)
          << " " << split(w->alignment_err, w->alignment_below, false) << " " << num(w->power_rel) << " "
          << num(w->power_quad_rel) << " " << num(w->atol) << " " << num(w->pos_err_rms_um) << " "
          << num(w->speed_err) << " " << num(w->alignment_err) << " " << num(w->pos_err_max_norev_um) << "\n";
      norev |= positive(w->pos_err_max_norev_um) && w->pos_err_max_norev_um < w->pos_err_max_um;
    }
    if (rows.empty()) dat << "nan nan nan nan nan nan nan nan nan nan nan nan nan\n";  // keep the index numbering
    dat << "\n\n";
  }
  const std::string dat_path = png_path + ".dat";
  write_file(dat_path, dat.str());
  const std::string D = analysis::gnuplot_quote(dat_path);
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::ostringstream g;
  char head[512];
  std::snprintf(head, sizeof head, "%s: %d cell%s, %.4g s simulated, %zu seed%s%s; reference %s at atol %.3g m",
                r.scenario.c_str(), r.cells, r.cells == 1 ? "" : "s", r.duration, r.seeds.size(), r.seeds.size() == 1 ? "" : "s",
                r.deterministic ? " (the scene does not depend on the seed)" : "", ref.integrator.c_str(), ref.atol);
  g << "set terminal pngcairo size 1400,1000 font \"DejaVu Sans,10\"\n"
    << "set output " << analysis::gnuplot_quote(png_path) << "\n"
    << "set multiplot layout 2,2 title " << analysis::gnuplot_quote(head) << "\n"
    << "set logscale xy\nset grid\nset format x \"10^{%L}\"\nset format y \"10^{%L}\"\n"
    << "set xlabel \"wall time per run (s)\"\nset key below maxrows 3\n";
  auto curves = [&](int ycol, const std::string& what, int pt) {
    std::ostringstream c;
    for (size_t i = 0; i < integrators.size(); ++i)
      c << (i ? ", \\\n     " : "") << D << " index " << i << " using 1:" << ycol << " with linespoints lw 2 pt " << pt
        << " ps 1.5 lc rgb \"" << colours[i % 5] << "\" title " << analysis::gnuplot_quote(integrators[i] + what);
    return c.str();
  };
  auto labels = [&](int ycol) {  // atol next to each point of the first column
    std::ostringstream c;
    for (size_t i = 0; i < integrators.size(); ++i)
      c << ", \\\n     " << D << " index " << i << " using 1:" << ycol
        << ":(sprintf(\"%.1e\", $9)) with labels offset char 0,1 font \",8\" tc rgb \"" << colours[i % 5]
        << "\" notitle";
    return c.str();
  };
  auto empty_panel = [&](const std::string& why) {
    g << "unset logscale xy\nset xrange [0:1]\nset yrange [0:1]\nunset tics\nset label 1 "
      << analysis::gnuplot_quote(why)
      << " at graph 0.5, 0.5 center\nplot -1 notitle\nunset label 1\nset tics\nset autoscale xy\nset logscale xy\n";
  };
  // (a)
  g << "set title " << analysis::gnuplot_quote("(a) positions at t = " + num(r.horizon, 4) + " s vs the reference, same seed") << "\n"
    << "set ylabel \"max error over particles (um)\"\n";
  if (has[0]) {
    g << "plot " << curves(2, norev ? ": all cells" : "", 7) << labels(2);
    if (norev)
      for (size_t i = 0; i < integrators.size(); ++i)
        g << ", \\\n     " << D << " index " << i << " using 1:13 with linespoints dt 2 lw 1.5 pt 6 ps 1.2 lc rgb \""
          << colours[i % 5] << "\" title "
          << analysis::gnuplot_quote(integrators[i] + ": cells that reversed in neither run (reversal timing left out)");
    g << "\n";
  }
  else
    empty_panel("no position error to show");
  // (b) with the seed spread
  auto observable = [&](int k, const char* title, const char* ylabel, int col_below, int col_all, double ci) {
    g << "set title " << analysis::gnuplot_quote(title) << "\nset ylabel " << analysis::gnuplot_quote(ylabel) << "\n";
    if (!has[k]) {
      empty_panel(k == 2 && r.cells < 2 ? "C needs at least two cells" : "no error to show");
      return;
    }
    std::ostringstream p;
    for (size_t i = 0; i < integrators.size(); ++i) {
      const std::string c = colours[i % 5];
      // the line through all points, filled symbols below the spread, open ones above
      p << (i ? ", \\\n     " : "") << D << " index " << i << " using 1:" << col_all << " with lines lw 2 lc rgb \"" << c << "\" title "
        << analysis::gnuplot_quote(integrators[i]) << ", \\\n     " << D << " index " << i << " using 1:" << col_below
        << " with points pt 7 ps 1.5 lc rgb \"" << c << "\" notitle, \\\n     " << D << " index " << i << " using 1:"
        << col_below + 1 << " with points pt 6 ps 1.5 lc rgb \"" << c << "\" notitle";
    }
    if (std::isfinite(ci) && ci > 0) {  // the constant sets the y range and the key, the arrow spans the panel
      g << "set arrow 3 from graph 0, first " << num(ci) << " to graph 1, first " << num(ci)
        << " nohead dt 2 lw 2 lc rgb \"black\"\n";
      p << ", \\\n     " << num(ci) << " with lines dt 2 lw 2 lc rgb \"black\" title "
        << analysis::gnuplot_quote("95% seed spread of the reference mean (filled: error below it)");
    } else
      g << "set label 2 " << analysis::gnuplot_quote(r.deterministic ? "deterministic scene: no seed-to-seed spread"
                                                                      : "spread undefined (one seed)")
        << " at graph 0.02, 0.95\n";
    g << "plot " << p.str() << labels(col_below) << "\nunset label 2\nunset arrow 3\n";
  };
  observable(1, "(b) time-mean speed / v_b over the run: |mean - reference mean|", "error (units of v_b)", 3, 11,
             ref.speed.ci95);
  observable(2, "(b) time-mean alignment C over the run: |mean - reference mean|", "error in C", 5, 12,
             ref.alignment.ci95);
  // (c)
  g << "set title \"(c) power balance |R| / integral P_{diss} (no reference needed)\"\n"
    << "set ylabel \"relative residual\"\n";
  if (has[3]) {
    g << "plot " << curves(7, "", 7) << labels(7);
    for (size_t i = 0; i < integrators.size(); ++i)
      g << ", \\\n     " << D << " index " << i << " using 1:8 with linespoints dt 3 lw 1 pt 6 lc rgb \""
        << colours[i % 5] << "\" title " << analysis::gnuplot_quote(integrators[i] + ": |cubic - trapezoid| (quadrature)");
    if (positive(ref.power_rel) && positive(ref.wall_s))
      g << ", \\\n     '-' using 1:2 with points pt 3 ps 2 lc rgb \"black\" title "
        << analysis::gnuplot_quote("reference " + ref.integrator + " " + num(ref.atol, 3)) << "\n"
        << num(ref.wall_s) << " " << num(ref.power_rel) << "\ne";
    g << "\n";
  } else {
    empty_panel("no residual to show");
  }
  g << "unset multiplot\n";
  analysis::run_gnuplot(g.str(), png_path);
}

std::string precision_table(const PrecisionReport& r) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-10s %8s %9s %8s %8s %9s %10s %10s %-12s %-12s %9s\n", "integrator", "atol_m",
                "wall_s", "accepted", "rejected", "rhs", "pos_max_um", "pos_rms_um", "speed_err", "C_err",
                "power_R");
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
    std::snprintf(line, sizeof line, "%-10s %8.1e %9.3f %8.0f %8.0f %9.0f %10.2e %10.2e %-12s %-12s %9.1e%s%s\n",
                  (w.reference ? "ref:" + w.integrator : w.integrator).c_str(), w.atol, w.wall_s, w.accepted,
                  w.rejected, w.rhs, w.pos_err_max_um, w.pos_err_rms_um, obs(w.speed_err, w.speed_below).c_str(),
                  obs(w.alignment_err, w.alignment_below).c_str(), w.power_rel,
                  w.failed ? (" (" + std::to_string(w.failed) + " seeds failed)").c_str() : "",
                  w.w4_retries > 0 ? (" [" + num(w.w4_retries, 3) + " W/4 retries]").c_str() : "");
    o << line;
  }
  std::snprintf(line, sizeof line,
                "reference means over %zu seed%s: speed/v_b = %.5f +- %.2g, C = %.4f +- %.2g (95%%); '(<sd)': error "
                "within that spread\n",
                r.seeds.size(), r.seeds.size() == 1 ? "" : "s", r.reference().speed.mean, r.reference().speed.ci95,
                r.reference().alignment.mean, r.reference().alignment.ci95);
  o << line;
  return o.str();
}

}  // namespace myxo
