#include "myxo/anisotropic_drag.hpp"

namespace myxo {

void AnisotropicDrag::velocity(const BodyAxes& ax, const Positions& F, int row_first, int row_last, Positions& v,
                               const std::vector<uint8_t>* restricted) const {
  const bool any = restricted && !restricted->empty();
  for (int p = row_first; p < row_last; ++p) {
    const double ft = ax.t.row(p).dot(F.row(p)), fn = ax.n.row(p).dot(F.row(p));
    const double inv_n = any && (*restricted)[p] ? inv_restricted_ : inv_n_;
    v.row(p) = (ft * inv_t_) * ax.t.row(p) + (fn * inv_n) * ax.n.row(p);
  }
}

}  // namespace myxo
