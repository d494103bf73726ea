// Orientation autocorrelation C^a(dt) and its decay time (thesis 2.2 "Analysis of results").
#include <cmath>
#include <algorithm>
#include <stdexcept>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

AutocorrelationAccumulator::AutocorrelationAccumulator(Orientation def, int max_lag)
    : def_(def), max_lag_(max_lag) {
  if (max_lag < -1) throw std::invalid_argument("AutocorrelationAccumulator: max_lag must be >= -1");
}

void AutocorrelationAccumulator::add(const Frame& f) {
  const int M = f.cells();
  if (cells_ < 0) {
    cells_ = M;
    t0_ = f.time;
  } else if (M != cells_) {
    throw std::invalid_argument("orientation autocorrelation: frames hold different numbers of cells");
  }
  if (frames_ == 1) {
    dt_ = f.time - t0_;
    if (!(dt_ > 0)) throw std::invalid_argument("orientation autocorrelation: frame times must increase");
  } else if (frames_ > 1) {
    const double expect = t0_ + frames_ * dt_;
    if (std::abs(f.time - expect) > 1e-6 * dt_)
      throw std::invalid_argument("orientation autocorrelation: frames are not equally spaced in time");
  }
  // Ring slot for this frame.
  const int cap = max_lag_ < 0 ? frames_ + 1 : max_lag_ + 1;
  const size_t stride = static_cast<size_t>(M) * 2;
  if (max_lag_ < 0) ring_.resize(static_cast<size_t>(cap) * stride);
  else if (ring_.empty()) ring_.resize(static_cast<size_t>(cap) * stride);
  const int slot = frames_ % cap;
  double* u = ring_.data() + static_cast<size_t>(slot) * stride;
  for (int c = 0; c < M; ++c) {
    double ox, oy;
    orientation(f, c, def_, ox, oy);
    // (cos 2theta, sin 2theta): cos 2(a - b) = cos2a cos2b + sin2a sin2b = 2cos^2(a-b) - 1.
    u[2 * c] = ox * ox - oy * oy;
    u[2 * c + 1] = 2 * ox * oy;
  }
  const int lags = max_lag_ < 0 ? frames_ : std::min(frames_, max_lag_);
  if (static_cast<int>(sum_.size()) < lags + 1) {
    sum_.resize(static_cast<size_t>(lags) + 1, 0.0);
    count_.resize(static_cast<size_t>(lags) + 1, 0);
  }
  for (int l = 0; l <= lags; ++l) {
    const double* v = ring_.data() + static_cast<size_t>((frames_ - l) % cap) * stride;
    double s = 0;
    for (int c = 0; c < M; ++c) s += u[2 * c] * v[2 * c] + u[2 * c + 1] * v[2 * c + 1];
    sum_[static_cast<size_t>(l)] += s;
    count_[static_cast<size_t>(l)] += 1;
  }
  ++frames_;
}

Autocorrelation AutocorrelationAccumulator::result() const {
  Autocorrelation a;
  a.dt = dt_;
  if (cells_ <= 0) return a;
  a.C.resize(sum_.size());
  for (size_t l = 0; l < sum_.size(); ++l)
    a.C[l] = sum_[l] / (static_cast<double>(count_[l]) * cells_);
  return a;
}

Autocorrelation orientation_autocorrelation(const std::vector<Frame>& frames, Orientation def, int max_lag) {
  AutocorrelationAccumulator acc(def, max_lag);
  for (const Frame& f : frames) acc.add(f);
  return acc.result();
}

DecayTime decay_time(const Autocorrelation& a, double threshold) {
  DecayTime d;
  for (size_t k = 0; k < a.C.size(); ++k) {
    if (a.C[k] < threshold) {
      d.reached = true;
      if (k == 0) {
        d.time = 0;
      } else {
        const double c0 = a.C[k - 1], c1 = a.C[k];
        d.time = a.dt * (static_cast<double>(k - 1) + (c0 - threshold) / (c0 - c1));
      }
      return d;
    }
  }
  return d;
}

}  // namespace myxo::analysis
