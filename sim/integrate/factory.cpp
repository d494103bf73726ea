#include <memory>
#include <stdexcept>

#include "myxo/dopri5.hpp"
#include "myxo/integrator.hpp"
#include "myxo/rosenbrock.hpp"

namespace myxo {

namespace {
// The run driver (Simulation::check_step) rejects any particle displacement above
// W/4 in one step, and the thesis maximum step is W/(4 v_b): a cell gliding at v_b
// meets the check with equality at the maximum step, and rounding trips it. The
// stiff integrator actually reaches the maximum step, so it stays 0.1% below it.
// (Dormand-Prince never gets there on this model: it is held at ~12 ms by stability.)
constexpr double kStiffMaxStepMargin = 0.999;
}  // namespace

std::unique_ptr<Integrator> make_integrator(const SolverParams& solver, double max_step) {
  if (solver.integrator == "dopri5")
    return std::make_unique<Dopri5>(solver.atol, max_step, solver.initial_step, solver.min_step);
  if (solver.integrator == "rosenbrock")
    return std::make_unique<Rosenbrock>(solver.atol, kStiffMaxStepMargin * max_step, solver.initial_step, solver.min_step,
                                        Rosenbrock::kJacobianMaxAge, solver.jacobian != "full",
                                        solver.jacobian == "contacts");
  throw std::invalid_argument("unknown integrator '" + solver.integrator + "'; allowed: dopri5, rosenbrock");
}

}  // namespace myxo
