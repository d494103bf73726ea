#include "myxo/simulation.hpp"

#include <omp.h>

#include <cmath>
#include <sstream>

namespace myxo {

Simulation::Simulation(const ModelParams& params, Population initial, uint64_t seed, int threads)
    : params_(params),
      pop_(std::move(initial)),
      model_(params),
      integrator_(make_integrator(params.solver, params.max_step())),
      reversals_(params),
      rng_(seed),
      threads_(threads > 0 ? threads : omp_get_max_threads()) {
  if (lateral_restriction_law().needed(params_)) restriction_ = std::make_unique<LateralRestriction>(params_.restriction);
  if (pop_.r.cols() != 2 && pop_.r.cols() != 3)
    throw std::invalid_argument("initial population has " + std::to_string(pop_.r.cols()) + " columns, not 2 or 3");
  if (pop_.N != params.cell.N)
    throw std::invalid_argument("initial population has " + std::to_string(pop_.N) +
                                " particles per cell, the model " + std::to_string(params.cell.N));
  wrap_cells_into_box(pop_, params.domain.periodic ? params.domain.side : 0.0);
  reversals_.initialise(pop_, 0.0, rng_);
  if (restriction_) update_restriction();
}

bool Simulation::advance_to(double t_end, const std::function<void(double)>& progress,
                            const std::function<bool()>& stop) {
  omp_set_num_threads(threads_);
  // Wall time without the hook's, counted also when the run stops with an IntegrationError.
  struct WallClock {
    Simulation& sim;
    const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    const double hook_before = sim.hook_wall_;
    ~WallClock() {
      sim.wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() -
                   (sim.hook_wall_ - hook_before);
    }
  } clock{*this};
  const double box = params_.domain.periodic ? params_.domain.side : 0.0;
  const double limit = 0.25 * params_.cell.W * (1 + 1e-9);  // rounding margin: a free cell moves exactly W/4 in a maximum step
  // Stop exactly on t_end; a remainder below 1e-9 of a step is not worth a step.
  while (t_end - t_ > 1e-12 * std::max(1.0, std::abs(t_end))) {
    if (stop && stop()) return false;  // between steps: the state is that of an accepted step
    scratch_ = pop_.r;
    const double t0 = t_;
    double h = 0;
    try {
      h = integrator_->step(*this, t_, pop_.r, t_end - t_);
    } catch (const IntegrationError& e) {
      fail_in_integrator(e.what());  // t_ and pop_.r are still those at the start of the step
    }
    const double disp = check_step(scratch_, h, limit);
    if (disp > limit) {
      // A particle moved more than W/4 (the thesis's collision-detection bound behind the
      // maximum step): take the step again, shorter. Only a step below the floor is a failure.
      pop_.r = scratch_;
      t_ = t0;
      integrator_->reset();
      const double shorter = h * 0.9 * limit / disp;
      if (shorter < params_.solver.min_step) fail(scratch_, "moves more than W/4 even in a step of " +
                                                               std::to_string(shorter) + " s");
      integrator_->set_next_step(shorter);
      ++displacement_limited_;
      continue;
    }
    if (hook_) {
      const auto h0 = std::chrono::steady_clock::now();
      hook_(StepView{t0, t_, scratch_, pop_.r, pop_, continues_});
      hook_wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
    }
    const int reversed = reversals_.apply(pop_, t_, rng_);
    bool changed = reversed > 0;
    reversal_count_ += reversed;
    if (restriction_) changed |= update_restriction();
    if (changed) integrator_->reset();  // the right-hand side changed: cached derivatives are stale
    continues_ = !changed;
    wrap_cells_into_box(pop_, box);  // whole-cell shifts: a symmetry of the equations
    if (progress) progress(t_);
  }
  t_ = std::max(t_, t_end);
  return true;
}

namespace {
// How far particle p moved: std::hypot in 2D (as always), the Euclidean norm in 3D.
double displacement(const Positions& now, const Positions& before, int p) {
  const double dx = now(p, 0) - before(p, 0), dy = now(p, 1) - before(p, 1);
  if (now.cols() == 2) return std::hypot(dx, dy);
  const double dz = now(p, 2) - before(p, 2);
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
}  // namespace

double Simulation::check_step(const Positions& before, double h, double limit) {
  // First the squared displacements, in a loop without branches or hypot (which was 2-3% of a
  // 10,000-rod run). Below limit^2 with a margin far above their rounding (a few ulp), every
  // hypot is below limit too, so the decisions are those of the exact loop; a non-finite state
  // fails the test and is named by the exact loop.
  const double* r = pop_.r.data();
  const double* b = before.data();
  const Eigen::Index n = pop_.r.size();
  const Eigen::Index cols = pop_.r.cols();
  double worst2 = 0, sum2 = 0;  // the sum carries a NaN or infinity, which max would drop
  for (Eigen::Index i = 0; i < n; i += cols) {
    double d2 = 0;
    for (Eigen::Index k = 0; k < cols; ++k) d2 += (r[i + k] - b[i + k]) * (r[i + k] - b[i + k]);
    worst2 = std::max(worst2, d2);
    sum2 += d2;
  }
  if (std::isfinite(sum2) && worst2 < limit * limit * (1 - 1e-9)) return std::sqrt(worst2);
  double worst = 0;
  for (int p = 0; p < pop_.particles(); ++p) {
    const double disp = displacement(pop_.r, before, p);
    if (!std::isfinite(disp)) {
      std::ostringstream why;
      why << "particle " << p % pop_.N << " has a non-finite position after a step of " << h << " s";
      fail(before, why.str(), p / pop_.N);
    }
    worst = std::max(worst, disp);
  }
  return worst;
}

void Simulation::fail_in_integrator(const std::string& what) {
  const int rows = pop_.particles();
  if (rows == 0) throw IntegrationError(what);  // no cell to name
  int p = integrator_->failed_row();
  std::string which = "largest (or a non-finite) error estimate";
  if (p < 0 || p >= rows) {  // no attempt was made: the particle with the largest (or a non-finite) velocity
    Positions v;
    model_.velocity(pop_, pop_.r, v);
    double largest = -1;
    for (int q = 0; q < rows; ++q) {
      const double s = v.row(q).norm();
      if (!std::isfinite(s)) {
        p = q;
        break;
      }
      if (s > largest) {
        largest = s;
        p = q;
      }
    }
    which = "largest (or a non-finite) velocity";
  }
  std::ostringstream why;
  why << "(its particle " << p % pop_.N << " has the " << which << "): " << what;
  fail(pop_.r, why.str(), p / pop_.N);
}

void Simulation::fail(const Positions& before, const std::string& why, int cell) {
  if (cell < 0) {  // the cell that moved most
    double worst = -1;
    for (int p = 0; p < pop_.particles(); ++p) {
      const double d = displacement(pop_.r, before, p);
      if (d > worst) {
        worst = d;
        cell = p / pop_.N;
      }
    }
  }
  std::ostringstream msg;
  msg << "unstable at t = " << t_ << " s: cell " << cell << " " << why << "; largest force on it: "
      << model_.dominant_term(pop_, before, cell);
  throw IntegrationError(msg.str());
}

bool Simulation::update_restriction() {
  // The forces at the accepted state: those of the integrator's last evaluation when it was there
  // (dopri5's FSAL stage; bit for bit the same), else one more evaluation.
  model_.remember_evaluations();
  if (!model_.last_forces(pop_, pop_.r, forces_)) model_.forces(pop_, pop_.r, forces_);
  return restriction_->update(pop_, forces_, model_.axes());
}

RunStats Simulation::stats() const {
  RunStats s;
  s.accepted = integrator_->stats().accepted;
  s.rejected = integrator_->stats().rejected;
  s.rhs_evaluations = integrator_->stats().rhs_evaluations;
  s.explicit_steps = integrator_->stats().explicit_steps;
  s.reversals = reversal_count_;
  s.wall_seconds = wall_;
  s.hook_seconds = hook_wall_;
  return s;
}

Frame Simulation::frame(bool with_velocity, bool with_segment_energy) {
  Frame f;
  f.time = t_;
  f.N = pop_.N;
  f.dims = static_cast<int>(pop_.r.cols());
  f.periodic = params_.domain.periodic;
  if (f.periodic) f.box[0] = f.box[1] = params_.domain.side;
  if (f.periodic && f.dims == 3) f.box[2] = params_.domain.side;  // the writer's z edge; z itself never wraps
  f.width = params_.cell.W;
  f.position.assign(pop_.r.data(), pop_.r.data() + pop_.r.size());
  f.direction.assign(pop_.ke.begin(), pop_.ke.end());
  if (with_velocity) {
    omp_set_num_threads(threads_);
    Positions v;
    model_.velocity(pop_, pop_.r, v);
    f.velocity.assign(v.data(), v.data() + v.size());
  }
  if (with_segment_energy) {
    omp_set_num_threads(threads_);
    f.segment_energy = model_.segment_energy(pop_, pop_.r);
  }
  return f;
}

ResumeState Simulation::resume_state() const {
  return {t_, integrator_->next_step(), rng_.state(), pop_.t_last_reversal, pop_.T_R};
}

void Simulation::restore(const ResumeState& s) {
  continues_ = false;
  t_ = s.time;
  integrator_->set_next_step(s.next_step);
  integrator_->reset();
  rng_.set_state(s.rng_state);
  pop_.t_last_reversal = s.t_last_reversal;
  pop_.T_R = s.T_R;
}

}  // namespace myxo
