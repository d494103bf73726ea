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

void AnisotropicDrag::velocity_of(const BodyAxes& ax, int p, const double* f, double* v,
                                  const std::vector<uint8_t>* restricted) const {
  const bool r = restricted && !restricted->empty() && (*restricted)[static_cast<size_t>(p)];
  const double inv_n = r ? inv_restricted_ : inv_n_;
  const int D = static_cast<int>(ax.t.cols());
  const double* t = ax.t.data() + static_cast<Eigen::Index>(p) * D;
  const double* n = ax.n.data() + static_cast<Eigen::Index>(p) * D;
  double ft = 0, fn = 0, fb = 0;
  for (int k = 0; k < D; ++k) {
    ft += t[k] * f[k];
    fn += n[k] * f[k];
  }
  const double* b = D == 3 ? ax.b.data() + static_cast<Eigen::Index>(p) * D : nullptr;
  if (b)
    for (int k = 0; k < D; ++k) fb += b[k] * f[k];
  for (int k = 0; k < D; ++k) v[k] = ft * inv_t_ * t[k] + fn * inv_n * n[k] + (b ? fb * inv_n * b[k] : 0.0);
}

void AnisotropicDrag::velocity(const BodyAxes& ax, const Positions& F, int row_first, int row_last, Positions& v,
                               const std::vector<uint8_t>* restricted) const {
  const uint8_t* flags = restricted && !restricted->empty() ? restricted->data() : nullptr;
  with_dim(F.cols(), [&](auto D) {
    drag<D.value>(ax, F, row_first, row_last, v, flags, inv_t_, inv_n_, inv_restricted_);
  });
}

}  // namespace myxo
