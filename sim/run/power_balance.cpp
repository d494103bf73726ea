#include "myxo/power_balance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace myxo {

PowerBalance::PowerBalance(const ModelParams& params) : model_(params) {}

PowerBalance::Sample PowerBalance::sample(const Population& pop, const Positions& r) {
  const Model::Power p = model_.power(pop, r);
  return {p.engine, p.dissipated, -p.conservative};
}

void PowerBalance::on_step(const StepView& s) {
  const bool continues = started_ && s.continues && !t_.empty() && t_.back() == s.t0;
  if (!continues) {
    if (!started_) {
      closed_.energy_start = model_.potential_energy(s.pop, s.r0).total();
      closed_.t_start = s.t0;
      started_ = true;
    } else {
      close_piece();
    }
    // The left end of the new piece, with the dynamics of this step (after the event).
    const Sample a = sample(s.pop, s.r0);
    t_.push_back(s.t0);
    pe_.push_back(a.engine);
    pd_.push_back(a.dissipated);
    pb_.push_back(a.balance);
  }
  const Sample b = sample(s.pop, s.r1);
  t_.push_back(s.t1);
  pe_.push_back(b.engine);
  pd_.push_back(b.dissipated);
  pb_.push_back(b.balance);
  last_.N = s.pop.N;
  last_.r = s.r1;
  last_.ke = s.pop.ke;
}

void PowerBalance::add_open_piece(PowerBalanceResult& r) const {
  if (t_.size() < 2) return;
  r.engine_work += integrate(t_, pe_);
  r.dissipated += integrate(t_, pd_);
  r.balance += integrate(t_, pb_);
  r.balance_trapezoid += integrate_trapezoid(t_, pb_);
  r.nodes += static_cast<long>(t_.size());
  ++r.pieces;
}

void PowerBalance::close_piece() {
  add_open_piece(closed_);
  t_.clear();
  pe_.clear();
  pd_.clear();
  pb_.clear();
}

PowerBalanceResult PowerBalance::result() {
  if (!started_) throw std::logic_error("PowerBalance::result: no step was fed");
  PowerBalanceResult r = closed_;
  add_open_piece(r);
  r.t_end = t_.empty() ? closed_.t_start : t_.back();
  r.energy_end = model_.potential_energy(last_, last_.r).total();
  return r;
}

double PowerBalance::integrate_trapezoid(const std::vector<double>& t, const std::vector<double>& f) {
  double s = 0;
  for (size_t i = 0; i + 1 < t.size(); ++i) s += 0.5 * (t[i + 1] - t[i]) * (f[i] + f[i + 1]);
  return s;
}

namespace {

// Integral over [a, b] of the polynomial interpolating (x[k], y[k]), k < n (n = 3 or 4), by
// 2-point Gauss-Legendre on [a, b]: exact for degree <= 3. Newton form, centred at a.
double interpolant_integral(const double* x, const double* y, int n, double a, double b) {
  double c[4], xs[4];
  for (int k = 0; k < n; ++k) {
    c[k] = y[k];
    xs[k] = x[k] - a;
  }
  for (int j = 1; j < n; ++j)  // divided differences
    for (int k = n - 1; k >= j; --k) c[k] = (c[k] - c[k - 1]) / (xs[k] - xs[k - j]);
  const double h = b - a, g = 0.5 / std::sqrt(3.0);
  double sum = 0;
  for (double u : {(0.5 - g) * h, (0.5 + g) * h}) {
    double p = c[n - 1];
    for (int k = n - 2; k >= 0; --k) p = p * (u - xs[k]) + c[k];
    sum += p;
  }
  return 0.5 * h * sum;
}

}  // namespace

double PowerBalance::integrate(const std::vector<double>& t, const std::vector<double>& f) {
  const int n = static_cast<int>(t.size());
  if (n < 2) return 0;
  if (n == 2) return integrate_trapezoid(t, f);
  if (n == 3) {
    const double a = t[1] - t[0], b = t[2] - t[1];
    if (std::min(a, b) > 1e-3 * std::max(a, b)) return interpolant_integral(t.data(), f.data(), 3, t[0], t[2]);
    return integrate_trapezoid(t, f);
  }
  double s = 0;
  for (int i = 0; i + 1 < n; ++i) {
    const int j = std::clamp(i - 1, 0, n - 4);  // stencil j .. j+3 holds [t_i, t_i+1]
    double lo = t[j + 1] - t[j], hi = lo;
    for (int k = j + 1; k < j + 3; ++k) {
      lo = std::min(lo, t[k + 1] - t[k]);
      hi = std::max(hi, t[k + 1] - t[k]);
    }
    if (lo > 1e-3 * hi)
      s += interpolant_integral(t.data() + j, f.data() + j, 4, t[i], t[i + 1]);
    else
      s += 0.5 * (t[i + 1] - t[i]) * (f[i] + f[i + 1]);
  }
  return s;
}

}  // namespace myxo
