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
      reversals_(params.reversal),
      rng_(seed),
      threads_(threads > 0 ? threads : omp_get_max_threads()) {
  if (pop_.N != params.cell.N)
    throw std::invalid_argument("initial population has " + std::to_string(pop_.N) +
                                " particles per cell, the model " + std::to_string(params.cell.N));
  wrap_cells_into_box(pop_, params.domain.periodic ? params.domain.side : 0.0);
  reversals_.initialise(pop_, 0.0, rng_);
}

void Simulation::advance_to(double t_end, const std::function<void(double)>& progress) {
  omp_set_num_threads(threads_);
  const auto start = std::chrono::steady_clock::now();
  const double box = params_.domain.periodic ? params_.domain.side : 0.0;
  // Stop exactly on t_end; a remainder below 1e-9 of a step is not worth a step.
  while (t_end - t_ > 1e-12 * std::max(1.0, std::abs(t_end))) {
    scratch_ = pop_.r;
    const double h = integrator_->step(*this, t_, pop_.r, t_end - t_);
    check_step(scratch_, h);
    const int reversed = reversals_.apply(pop_, t_, rng_);
    if (reversed > 0) {
      reversal_count_ += reversed;
      integrator_->reset();  // the right-hand side changed: cached derivatives are stale
    }
    wrap_cells_into_box(pop_, box);  // whole-cell shifts: a symmetry of the equations
    if (progress) progress(t_);
  }
  t_ = std::max(t_, t_end);
  wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Simulation::check_step(const Positions& before, double h) {
  const double limit = 0.25 * params_.cell.W;
  for (int p = 0; p < pop_.particles(); ++p) {
    const double dx = pop_.r(p, 0) - before(p, 0), dy = pop_.r(p, 1) - before(p, 1);
    const double disp = std::hypot(dx, dy);
    if (!(disp <= limit)) {  // also catches NaN
      std::ostringstream msg;
      msg << "unstable at t = " << t_ << " s: cell " << p / pop_.N << " particle " << p % pop_.N
          << (std::isfinite(disp) ? " moved " + std::to_string(disp * 1e6) + " um in one step of " +
                                        std::to_string(h) + " s (limit W/4)"
                                  : std::string(" has a non-finite position"));
      throw IntegrationError(msg.str());
    }
  }
}

RunStats Simulation::stats() const {
  RunStats s;
  s.accepted = integrator_->stats().accepted;
  s.rejected = integrator_->stats().rejected;
  s.rhs_evaluations = integrator_->stats().rhs_evaluations;
  s.reversals = reversal_count_;
  s.wall_seconds = wall_;
  return s;
}

Frame Simulation::frame(bool with_velocity, bool with_segment_energy) {
  Frame f;
  f.time = t_;
  f.N = pop_.N;
  f.dims = 2;
  f.periodic = params_.domain.periodic;
  if (f.periodic) f.box[0] = f.box[1] = params_.domain.side;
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
  t_ = s.time;
  integrator_->set_next_step(s.next_step);
  integrator_->reset();
  rng_.set_state(s.rng_state);
  pop_.t_last_reversal = s.t_last_reversal;
  pop_.T_R = s.T_R;
}

}  // namespace myxo
