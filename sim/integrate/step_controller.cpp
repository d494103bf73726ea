// The step-size controller shared by Dopri5 and Rosenbrock (step_controller.hpp).
#include "myxo/step_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace myxo {

namespace {
// The first row with a non-finite error estimate or new state, else the row with the largest
// error estimate; -1 without an attempt. Computed only when a step gives up, so it costs
// nothing on accepted or ordinary rejected steps.
int failed_row_of(const Positions* err_p, const Positions* y_new_p) {
  if (!err_p || !y_new_p) return -1;
  const Positions &err = *err_p, &y_new = *y_new_p;
  int worst = -1;
  double largest = -1;
  for (Eigen::Index p = 0; p < err.rows(); ++p) {
    const double e = std::max(std::abs(err(p, 0)), std::abs(err(p, 1)));
    if (!std::isfinite(e) || !y_new.row(p).allFinite()) return static_cast<int>(p);
    if (e > largest) {
      largest = e;
      worst = static_cast<int>(p);
    }
  }
  return worst;
}
}  // namespace

StepController::StepController(std::string method, double atol, double max_step, double min_step, int order,
                               bool predictive)
    : method_(std::move(method)),
      atol_(atol),
      max_step_(max_step),
      min_step_(min_step),
      exponent_(-1.0 / order),
      predictive_(predictive) {}

double StepController::first_attempt(double proposal, double h_max) {
  rejected_ = false;
  rejected_err_ = rejected_y_ = nullptr;
  return std::min({proposal, max_step_, h_max});
}

void StepController::check_floor(double h, double h_max, double t, int& failed_row) const {
  // Below the floor only by error control: a last step clipped to the end time may be shorter.
  if (!(h < min_step_ && h < h_max)) return;
  std::ostringstream msg;
  msg << method_ << " step collapsed to " << h << " s (floor " << min_step_ << " s) at t = " << t << " s";
  failed_row = failed_row_of(rejected_err_, rejected_y_);
  throw IntegrationError(msg.str());
}

bool StepController::judge(const Positions& err, const Positions& y_new) {
  err_ = err.cwiseAbs().maxCoeff() / atol_;
  // maxCoeff may skip NaN entries: the new state is checked as well.
  finite_ = std::isfinite(err_) && y_new.allFinite();
  if (finite_ && err_ <= 1.0) return true;
  rejected_err_ = &err;
  rejected_y_ = &y_new;
  return false;
}

double StepController::accept(double h, StepStats& stats) {
  ++stats.accepted;
  max_accepted_err_ = std::max(max_accepted_err_, err_);
  // Safety factor 0.9, growth at most 5x, none right after a rejection.
  double fac = err_ > 0 ? 0.9 * std::pow(err_, exponent_) : 5.0;
  fac = std::min(rejected_ ? 1.0 : 5.0, std::max(0.2, fac));
  if (predictive_) {
    // Gustafsson's predictive controller (Hairer & Wanner II, IV.8, Eq. 8.21, as in RADAU5): the
    // error's growth since the last accepted step predicts the next one; the smaller factor wins.
    const double e = std::max(1e-2, err_);
    if (h_acc_ > 0) fac = std::min(fac, std::min(5.0, std::max(0.2, 0.9 * (h / h_acc_) * std::pow(e * e / err_acc_, exponent_))));
    h_acc_ = h;
    err_acc_ = e;
  }
  return std::min(max_step_, h * fac);
}

double StepController::reject(double h, StepStats& stats) {
  ++stats.rejected;
  rejected_ = true;
  // A non-finite estimate or state is never accepted: shrink hard. (With a finite, small
  // estimate the ordinary factor would grow h without bound and never reach the floor.)
  return h * (finite_ ? std::max(0.2, 0.9 * std::pow(err_, exponent_)) : 0.1);
}

}  // namespace myxo
