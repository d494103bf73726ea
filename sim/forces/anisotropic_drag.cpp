#include "myxo/anisotropic_drag.hpp"

namespace myxo {

namespace {
// v = (t.F/zeta^t) t + (n.F/zeta^n) n (+ (b.F/zeta^n) b in 3D, D27).
template <int D>
void drag(const BodyAxes& ax, const Positions& F, int row_first, int row_last, Positions& v, const uint8_t* restricted,
          double inv_t, double inv_n_free, double inv_restricted) {
  for (int p = row_first; p < row_last; ++p) {
    const auto f = at<D>(F, p);
    const auto t = at<D>(ax.t, p), n = at<D>(ax.n, p);
    const double ft = t.dot(f), fn = n.dot(f);
    const double inv_n = restricted && restricted[p] ? inv_restricted : inv_n_free;
    if constexpr (D == 2) {
      at<D>(v, p) = (ft * inv_t) * t + (fn * inv_n) * n;
    } else {
      const auto b = at<D>(ax.b, p);
      const double fb = b.dot(f);
      at<D>(v, p) = (ft * inv_t) * t + (fn * inv_n) * n + (fb * inv_n) * b;
    }
  }
}
}  // namespace

void AnisotropicDrag::velocity(const BodyAxes& ax, const Positions& F, int row_first, int row_last, Positions& v,
                               const std::vector<uint8_t>* restricted) const {
  const uint8_t* flags = restricted && !restricted->empty() ? restricted->data() : nullptr;
  with_dim(F.cols(), [&](auto D) {
    drag<D.value>(ax, F, row_first, row_last, v, flags, inv_t_, inv_n_, inv_restricted_);
  });
}

}  // namespace myxo
