// What the two integrators share beyond the interface: the row named when a step collapses.
#include <algorithm>
#include <cmath>

#include "myxo/integrator.hpp"

namespace myxo {

void Integrator::note_failure(const Positions* err_p, const Positions* y_new_p) {
  failed_row_ = -1;
  if (!err_p || !y_new_p) return;
  const Positions &err = *err_p, &y_new = *y_new_p;
  int worst = -1;
  double largest = -1;
  for (Eigen::Index p = 0; p < err.rows(); ++p) {
    const double e = std::max(std::abs(err(p, 0)), std::abs(err(p, 1)));
    if (!std::isfinite(e) || !y_new.row(p).allFinite()) {
      failed_row_ = static_cast<int>(p);
      return;
    }
    if (e > largest) {
      largest = e;
      worst = static_cast<int>(p);
    }
  }
  failed_row_ = worst;
}

}  // namespace myxo
