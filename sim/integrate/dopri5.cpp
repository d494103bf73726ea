// Dormand-Prince 5(4) (Dormand & Prince 1980; Hairer, Norsett & Wanner, Solving ODEs I, II.5),
// first same as last, with absolute error control on positions.
#include "myxo/dopri5.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace myxo {

namespace {
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
// Error coefficients: b - b* (5th minus 4th order weights).
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
}  // namespace

void Dopri5::detect_stiffness(double h_lambda, double t) {
  last_h_lambda_ = h_lambda;
  if (h_lambda > 3.25) {
    nonstiff_ = 0;
    if (++stiff_count_ >= 15 && !stiff_detected_) {
      stiff_detected_ = true;
      stiff_time_ = t;
    }
  } else if (++nonstiff_ == 6) {
    stiff_count_ = 0;
  }
}

std::string Dopri5::advice() const {
  if (!stiff_detected_) return "";
  std::ostringstream msg;
  msg << "the problem became stiff at t = " << stiff_time_
      << " s (Dormand-Prince held at its stability limit, h |lambda| > 3.25 for 15 steps): "
         "the stiff integrator (solver.integrator = \"rosenbrock\") would be faster";
  return msg.str();
}

Dopri5::Dopri5(double atol, double max_step, double initial_step, double min_step)
    : ctl_("Dormand-Prince", atol, max_step, min_step, 5) {
  h_ = std::min(initial_step, max_step);
}

double Dopri5::step(OdeSystem& sys, double& t, Positions& y, double h_max) {
  const auto rows = y.rows();
  for (Positions* k : {&k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &ytmp_, &ynew_})
    if (k->rows() != rows || k->cols() != y.cols()) k->resize(rows, y.cols());
  if (!fsal_valid_) {
    sys.rhs(t, y, k1_);
    ++stats_.rhs_evaluations;
    fsal_valid_ = true;
  }
  double h = ctl_.first_attempt(h_, h_max);
  for (;;) {
    ctl_.check_floor(h, h_max, t, failed_row_);
    ytmp_ = y + h * a21 * k1_;
    sys.rhs(t + c2 * h, ytmp_, k2_);
    ytmp_ = y + h * (a31 * k1_ + a32 * k2_);
    sys.rhs(t + c3 * h, ytmp_, k3_);
    ytmp_ = y + h * (a41 * k1_ + a42 * k2_ + a43 * k3_);
    sys.rhs(t + c4 * h, ytmp_, k4_);
    ytmp_ = y + h * (a51 * k1_ + a52 * k2_ + a53 * k3_ + a54 * k4_);
    sys.rhs(t + c5 * h, ytmp_, k5_);
    ytmp_ = y + h * (a61 * k1_ + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
    sys.rhs(t + h, ytmp_, k6_);
    ynew_ = y + h * (b1 * k1_ + b3 * k3_ + b4 * k4_ + b5 * k5_ + b6 * k6_);
    sys.rhs(t + h, ynew_, k7_);
    stats_.rhs_evaluations += 6;
    // Stiffness estimate (Hairer's DOPRI5): k7 and k6 are f at t+h at y_new and at
    // the stage-6 point, so h |lambda| ~ h ||k7 - k6|| / ||y_new - y_stage6||.
    const double st_num = (k7_ - k6_).squaredNorm(), st_den = (ynew_ - ytmp_).squaredNorm();
    // The error estimate goes to ytmp_ (the stage-6 point is no longer needed).
    ytmp_ = h * (e1 * k1_ + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_);
    if (ctl_.judge(ytmp_, ynew_)) {
      h_ = ctl_.accept(h, stats_);
      detect_stiffness(st_den > 0 ? h * std::sqrt(st_num / st_den) : 0.0, t + h);
      t += h;
      y.swap(ynew_);
      k1_.swap(k7_);
      return h;
    }
    h = ctl_.reject(h, stats_);
  }
}

}  // namespace myxo
