#pragma once
// Anisotropic overdamped drag (thesis 2.2): v = (t.F/zeta^t) t + (n.F/zeta^n) n (3D: + (b.F/zeta^n) b,
// thesis 6.2, D27), with
// zeta^t = (F^e/N)/v_b and zeta^n = 2 zeta^t (Table 2.1). A particle under lateral restriction
// (thesis 3.2, lateral_restriction.hpp) has zeta^n = drag_ratio * zeta^t.
#include <cstdint>
#include <vector>

#include "myxo/body_axes.hpp"

namespace myxo {

class AnisotropicDrag {
 public:
  AnisotropicDrag(double zeta_t, double zeta_n, double restricted_ratio = 1.0)
      : inv_t_(1.0 / zeta_t), inv_n_(1.0 / zeta_n), inv_restricted_(1.0 / (restricted_ratio * zeta_t)) {}
  // restricted: per-particle flags, or nullptr / empty for none. v must have F's shape.
  void velocity(const BodyAxes& ax, const Positions& F, int row_first, int row_last, Positions& v,
                const std::vector<uint8_t>* restricted = nullptr) const;
  // v = M_p f for one particle row p: the same mobility (f and v: F.cols() entries).
  void velocity_of(const BodyAxes& ax, int p, const double* f, double* v,
                   const std::vector<uint8_t>* restricted = nullptr) const;
 private:
  double inv_t_, inv_n_, inv_restricted_;
};

}  // namespace myxo
