// Two-cell collision measures: orientational stability C_t2 (thesis 3.2 "Analysis of results"),
// pair alignment C and the "effective collision" filter (thesis 2.3).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

namespace {
void check_same(const Frame& a, const Frame& b) {
  if (a.cells() != b.cells() || a.N != b.N)
    throw std::invalid_argument("two-cell collision: frames hold different cells");
}
}  // namespace

double orientational_stability(const Frame& initial, const Frame& final, Orientation def) {
  check_same(initial, final);
  const int K = initial.cells();
  if (K == 0) return 1.0;
  double sum = 0;
  for (int j = 0; j < K; ++j) {
    double ax, ay, bx, by;
    orientation(initial, j, def, ax, ay);
    orientation(final, j, def, bx, by);
    const double c = ax * bx + ay * by;  // cos theta for unit vectors
    sum += 2 * c * c - 1;
  }
  return sum / K;
}

double max_turn_degrees(const Frame& initial, const Frame& final, Orientation def) {
  check_same(initial, final);
  double worst = 0;
  for (int j = 0; j < initial.cells(); ++j) {
    double ax, ay, bx, by;
    orientation(initial, j, def, ax, ay);
    orientation(final, j, def, bx, by);
    // atan2 of cross and dot: accurate also for small angles.
    const double ang = std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by);
    worst = std::max(worst, ang * 180.0 / 3.14159265358979323846);
  }
  return worst;
}

namespace {
bool is_effective(double max_turn_deg, double threshold_deg) { return max_turn_deg >= threshold_deg; }
}  // namespace

bool effective_collision(const Frame& initial, const Frame& final, Orientation def, double threshold_deg) {
  return is_effective(max_turn_degrees(initial, final, def), threshold_deg);
}

TwoCellCollision two_cell_collision(const Frame& initial, const Frame& final, Orientation def,
                                    double threshold_deg) {
  TwoCellCollision r;
  r.C_t2 = orientational_stability(initial, final, def);
  r.C_initial = alignment(initial, def);
  r.C_final = alignment(final, def);
  r.max_turn_deg = max_turn_degrees(initial, final, def);
  r.effective = is_effective(r.max_turn_deg, threshold_deg);
  return r;
}

}  // namespace myxo::analysis
