#pragma once
// One run: population + model + integrator + events. advance_to() steps until
// the requested time exactly (the last step is clipped), running events after
// every accepted step. Same parameters, seed and thread count: same trajectory
// bit for bit.
#include <chrono>
#include <functional>
#include <memory>
#include <vector>

#include "myxo/frame.hpp"
#include "myxo/integrator.hpp"
#include "myxo/laws/lateral_restriction.hpp"
#include "myxo/model.hpp"
#include "myxo/params.hpp"
#include "myxo/population.hpp"
#include "myxo/reversals.hpp"
#include "myxo/rng.hpp"

namespace myxo {

struct RunStats {
  long accepted = 0, rejected = 0, rhs_evaluations = 0, reversals = 0;
  long explicit_steps = 0;  // rosenbrock: accepted steps taken explicitly (degenerate cell shapes)
  double wall_seconds = 0;  // time spent in advance_to, without the step hook's
  double hook_seconds = 0;  // wall time spent in the step hook
};

// What a step hook sees: one accepted step [t0, t1] from r0 to r1 (the W/4 check passed), before
// the events run (reversals, lateral restriction, periodic wrap). pop holds the engine directions
// and restriction flags the step was taken with, and pop.r == r1.
struct StepView {
  double t0, t1;
  const Positions& r0;
  const Positions& r1;
  const Population& pop;
  // True when the previous hooked step ended at t0 and nothing changed the right-hand side since
  // (no reversal, no restriction change, no restore); a periodic wrap of whole cells may have
  // shifted r0 by box lengths (a symmetry). False on the first step and after an event.
  bool continues;
};

// Everything beyond positions and directions needed to continue a run exactly.
struct ResumeState {
  double time = 0;
  double next_step = 0;
  uint64_t rng_state = 0;
  std::vector<double> t_last_reversal, T_R;
};

class Simulation final : private OdeSystem {
 public:
  // threads <= 0: all cores. Positions are wrapped into a periodic box.
  Simulation(const ModelParams& params, Population initial, uint64_t seed, int threads = 0);

  // progress (optional) is called after every accepted step with the current time. stop
  // (optional) is asked before every step: when it says true, advance_to returns false at once,
  // with t < t_end and the state that of the last accepted step (a signal's stop: the caller
  // drops this partial interval; a resume from the last frame's checkpoint continues exactly).
  // Returns true when t_end was reached.
  bool advance_to(double t_end, const std::function<void(double)>& progress = {},
                  const std::function<bool()>& stop = {});
  // Drops the integrator's cached derivative so that the next step starts from
  // the state alone: a run resumed from this point continues bit for bit.
  void sync_point() { integrator_->reset(); }
  double time() const { return t_; }
  const Population& population() const { return pop_; }
  const ModelParams& params() const { return params_; }
  RunStats stats() const;
  std::vector<std::string> force_terms() const { return model_.term_names(); }
  // The integrator's word on its own choice (e.g. stiffness detected), or "".
  std::string integrator_advice() const { return integrator_->advice(); }
  // Steps taken again because a particle moved more than W/4.
  long displacement_limited_steps() const { return displacement_limited_; }
  // Called after every accepted step (see StepView); its wall time is counted in
  // RunStats::hook_seconds, not in wall_seconds. An empty function removes it.
  void set_step_hook(std::function<void(const StepView&)> hook) { hook_ = std::move(hook); }

  // A frame of the current state; velocities and strain energies computed only when asked for.
  Frame frame(bool with_velocity, bool with_segment_energy = false);

  ResumeState resume_state() const;
  void restore(const ResumeState& s);  // positions/directions must already be in the population

 private:
  void rhs(double /*t*/, const Positions& y, Positions& dydt) override { model_.velocity(pop_, y, dydt); }
  int block_rows() const override { return pop_.N; }
  bool block_rhs(const Positions& y, Positions& dydt) override { return model_.cell_velocity(pop_, y, dydt); }
  int block_reach() const override { return model_.cell_reach(); }
  bool add_block_coupling(const Positions& y, Eigen::MatrixXd& J) override {
    return model_.add_cell_stiffness(pop_, y, J);
  }
  void block_residual(const Positions& U, Positions& out) override { model_.contact_residual(pop_, U, out); }
  bool degenerate(const Positions& y) const override { return model_.degenerate_geometry(pop_, y); }
  // The largest particle displacement of the step if it may exceed `limit`, else some value
  // below limit (the exact maximum is only needed to shorten a step); throws on a non-finite state.
  double check_step(const Positions& before, double h, double limit);
  // Throws IntegrationError "unstable at t = ... s: cell <c> <why>; largest force on it: <term>".
  // cell < 0: the cell that moved most from `before`.
  [[noreturn]] void fail(const Positions& before, const std::string& why, int cell = -1);
  // The integrator gave up (step below solver.min_step): fail() with the integrator's text, naming
  // the cell of the particle with the largest error estimate in the last rejected attempt
  // (Integrator::failed_row; a non-finite estimate first), else with the largest velocity.
  [[noreturn]] void fail_in_integrator(const std::string& what);
  // Lateral restriction (thesis 3.2) from the forces at the current state; true if any flag changed.
  bool update_restriction();

  ModelParams params_;
  Population pop_;
  Model model_;
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<LateralRestriction> restriction_;  // when the scene has lateral restriction
  Reversals reversals_;
  Rng rng_;
  int threads_;
  double t_ = 0;
  long reversal_count_ = 0;
  double wall_ = 0, hook_wall_ = 0;
  std::function<void(const StepView&)> hook_;
  bool continues_ = false;  // for StepView::continues
  Positions scratch_, forces_;
  long displacement_limited_ = 0;
};

}  // namespace myxo
