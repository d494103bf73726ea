// Work-precision of the integrators on a scenario (myxo/precision.hpp, docs/NUMERICS.md): the
// runs and their aggregation. Its files: precision_io.cpp, precision_plot.cpp.
#include "myxo/precision.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "myxo/analysis.hpp"
#include "myxo/integrator.hpp"
#include "myxo/output.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/simulation.hpp"
#include "myxo/units.hpp"
#include "precision_internal.hpp"

namespace myxo {

using precision_detail::kNaN;
using precision_detail::num;

namespace {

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
    const double e = units::to_um(d.norm());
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
  ModelParams m = s.model;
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
  double speed_sum = 0, align_sum = 0, cluster_sum = 0, cpu = 0;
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
        cluster_sum += analysis::find_clusters(f).clustered_fraction;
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
  run.clustered = sim.population().cells() >= 2 ? cluster_sum / run.frames : kNaN;
  run.power = balance.result();
  return run;
}

PrecisionRow aggregate(const std::vector<const PrecisionRun*>& runs, bool deterministic) {
  PrecisionRow row;
  row.reference = runs.front()->reference;
  row.integrator = runs.front()->integrator;
  row.atol = runs.front()->atol;
  row.seeds = static_cast<int>(runs.size());
  std::vector<double> speed, align, clustered;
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
    if (std::isfinite(r->clustered)) clustered.push_back(r->clustered);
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
  row.clustered = ensemble(clustered, deterministic);
  return row;
}

void compare(PrecisionRow& row, const PrecisionRow& ref) {
  auto err = [](const EnsembleStat& a, const EnsembleStat& r, double& e, int& below) {
    e = a.n > 0 && r.n > 0 ? std::abs(a.mean - r.mean) : kNaN;
    below = std::isfinite(e) && std::isfinite(r.ci95) ? (e <= r.ci95 ? 1 : 0) : -1;
  };
  err(row.speed, ref.speed, row.speed_err, row.speed_below);
  err(row.alignment, ref.alignment, row.alignment_err, row.alignment_below);
  err(row.clustered, ref.clustered, row.clustered_err, row.clustered_below);
  if (row.reference) {
    row.speed_err = row.alignment_err = row.clustered_err = kNaN;
    row.speed_below = row.alignment_below = row.clustered_below = -1;
  }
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

}  // namespace myxo
