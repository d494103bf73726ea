#include "myxo/block_lu.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

namespace myxo {

namespace {

// In place: A (n x n, column-major) = P L U, with n = kN when kN > 0 (constant trip counts, the
// elimination steps unrolled) and n_runtime otherwise.
template <int kN>
void eliminate(double* __restrict A, int* __restrict piv, int n_runtime) {
  const int n = kN > 0 ? kN : n_runtime;
#pragma GCC unroll 32
  for (int k = 0; k < n; ++k) {
    int p = k;
    double best = std::abs(A[k + k * n]);
    for (int i = k + 1; i < n; ++i)
      if (std::abs(A[i + k * n]) > best) {
        best = std::abs(A[i + k * n]);
        p = i;
      }
    piv[k] = p;
    if (p != k)
      for (int j = 0; j < n; ++j) std::swap(A[k + j * n], A[p + j * n]);
    const double inv = 1.0 / A[k + k * n];
    A[k + k * n] = inv;  // U's diagonal is kept as its reciprocal: substitute multiplies
    for (int i = k + 1; i < n; ++i) A[i + k * n] *= inv;
    for (int j = k + 1; j < n; ++j) {
      const double a = A[k + j * n];
      for (int i = k + 1; i < n; ++i) A[i + j * n] -= A[i + k * n] * a;
    }
  }
}

// x <- (P L U)^-1 x for the factors of eliminate(), n as there.
template <int kN>
void substitute(const double* __restrict A, const int* __restrict piv, double* __restrict x, int n_runtime) {
  const int n = kN > 0 ? kN : n_runtime;
  for (int k = 0; k < n; ++k)
    if (piv[k] != k) std::swap(x[k], x[piv[k]]);
#pragma GCC unroll 32
  for (int j = 0; j < n; ++j) {  // L y = P x (unit lower), by columns
    const double xj = x[j];
    const double* l = A + j * n;
    for (int i = j + 1; i < n; ++i) x[i] -= l[i] * xj;
  }
#pragma GCC unroll 32
  for (int j = n - 1; j >= 0; --j) {  // U x = y, by columns
    const double* u = A + j * n;
    x[j] *= u[j];  // u[j] holds 1 / U(j, j): a product, not a division, on the chain of the solve
    const double xj = x[j];
    for (int i = 0; i < j; ++i) x[i] -= u[i] * xj;
  }
}

// Banded variants for blocks whose entries vanish beyond kKL below and kKU above the diagonal
// (a cell's springs couple particles up to two apart: half-bandwidth 5 at N = 10 in 2D, 8 in
// 3D). The same pivots as eliminate() (rows beyond k + kKL are zero in column k), but the rows of
// L already computed are not swapped (LAPACK's gbtrf layout); U's band grows to kKL + kKU.
template <int kN, int kKL, int kKU>
void eliminate_banded(double* __restrict A, int* __restrict piv) {
  constexpr int n = kN;
#pragma GCC unroll 32
  for (int k = 0; k < n; ++k) {
    const int last = std::min(n - 1, k + kKL), ucol = std::min(n - 1, k + kKL + kKU);
    int p = k;
    double best = std::abs(A[k + k * n]);
    for (int i = k + 1; i <= last; ++i)
      if (std::abs(A[i + k * n]) > best) {
        best = std::abs(A[i + k * n]);
        p = i;
      }
    piv[k] = p;
    if (p != k)
      for (int j = k; j <= ucol; ++j) std::swap(A[k + j * n], A[p + j * n]);
    const double inv = 1.0 / A[k + k * n];
    A[k + k * n] = inv;
    for (int i = k + 1; i <= last; ++i) A[i + k * n] *= inv;
    for (int j = k + 1; j <= ucol; ++j) {
      const double a = A[k + j * n];
      for (int i = k + 1; i <= last; ++i) A[i + j * n] -= A[i + k * n] * a;
    }
  }
}

template <int kN, int kKL, int kKU>
void substitute_banded(const double* __restrict A, const int* __restrict piv, double* __restrict x) {
  constexpr int n = kN;
#pragma GCC unroll 32
  for (int k = 0; k < n; ++k) {  // L y = P x, each swap applied at its step
    if (piv[k] != k) std::swap(x[k], x[piv[k]]);
    const double xk = x[k];
    for (int i = k + 1; i <= std::min(n - 1, k + kKL); ++i) x[i] -= A[i + k * n] * xk;
  }
#pragma GCC unroll 32
  for (int j = n - 1; j >= 0; --j) {  // U x = y, by columns, within U's band
    x[j] *= A[j + j * n];
    const double xj = x[j];
    // Rows max(0, j - kKL - kKU) ... j - 1 in ascending order, counted as j - i (so that GCC's
    // -Warray-bounds at -O2 with the sanitizers sees no negative index).
    for (int m = std::min(j, kKL + kKU); m >= 1; --m) x[j - m] -= A[j - m + j * n] * xj;
  }
}

// The band the banded variants assume for blocks of size nb (0: none, always dense).
constexpr int band_of(int nb) { return nb == 20 ? 5 : nb == 30 ? 8 : 0; }

// Whether the kN x kN block A (column-major) is zero beyond band_of(kN) off the diagonal: every
// entry outside the band read once, without branches (a NaN there counts as non-zero).
template <int kN>
bool within_band(const double* A) {
  constexpr int band = band_of(kN);
  if constexpr (band == 0) {
    return false;
  } else {
    bool nonzero = false;
    for (int j = 0; j < kN; ++j) {
      for (int i = 0; i < j - band; ++i) nonzero |= A[i + j * kN] != 0;
      for (int i = j + band + 1; i < kN; ++i) nonzero |= A[i + j * kN] != 0;
    }
    return !nonzero;
  }
}

// A = d I - Jc factored into A (kN x kN, column-major), its pivots into piv; banded: 1 (within
// band_of(kN)), 0 (not), -1 (not known: checked here, and returned). kN > 0: on a local copy, so
// that the compiler sees a small array of known size that nothing else can alias and vectorises
// the constant-count loops without run-time checks; the same operations on each element in the
// same order as at a run-time size.
template <int kN>
bool factor(const double* Jc, double d, double* A, int* piv, int n_runtime, int banded) {
  if constexpr (kN > 0) {
    double M[kN * kN];
    for (int k = 0; k < kN * kN; ++k) M[k] = -Jc[k];
    for (int i = 0; i < kN; ++i) M[i + i * kN] += d;
    const bool within = banded < 0 ? within_band<kN>(M) : banded > 0;
    if constexpr (band_of(kN) > 0) {
      if (within)
        eliminate_banded<kN, band_of(kN), band_of(kN)>(M, piv);
      else
        eliminate<kN>(M, piv, kN);
    } else {
      eliminate<kN>(M, piv, kN);
    }
    for (int k = 0; k < kN * kN; ++k) A[k] = M[k];
    return within;
  } else {
    const size_t sq = static_cast<size_t>(n_runtime) * n_runtime;
    for (size_t k = 0; k < sq; ++k) A[k] = -Jc[k];
    for (int i = 0; i < n_runtime; ++i) A[i + static_cast<size_t>(i) * n_runtime] += d;
    eliminate<0>(A, piv, n_runtime);
    return false;
  }
}

template <int kN>
void solve(const double* A, const int* piv, double* x, int n_runtime, bool banded) {
  if constexpr (kN > 0) {
    double v[kN];
    for (int k = 0; k < kN; ++k) v[k] = x[k];
    if constexpr (band_of(kN) > 0) {
      if (banded)
        substitute_banded<kN, band_of(kN), band_of(kN)>(A, piv, v);
      else
        substitute<kN>(A, piv, v, kN);
    } else {
      substitute<kN>(A, piv, v, kN);
    }
    for (int k = 0; k < kN; ++k) x[k] = v[k];
  } else {
    substitute<0>(A, piv, x, n_runtime);
  }
}

template <class Fn>
void with_size(int nb, Fn&& fn) {
  switch (nb) {
    case 4: fn(std::integral_constant<int, 4>{}); break;    // N = 2, 2D (rods)
    case 6: fn(std::integral_constant<int, 6>{}); break;    // N = 2, 3D
    case 20: fn(std::integral_constant<int, 20>{}); break;  // N = 10, 2D
    case 30: fn(std::integral_constant<int, 30>{}); break;  // N = 10, 3D
    default: fn(std::integral_constant<int, 0>{}); break;
  }
}

}  // namespace

void BlockLU::factorize(const double* J, int nb, int blocks, double d, bool same_J) {
  const bool known = same_J && nb == nb_ && blocks == blocks_ && banded_.size() == static_cast<size_t>(blocks);
  nb_ = nb;
  blocks_ = blocks;
  const size_t sq = static_cast<size_t>(nb) * nb;
  lu_.resize(sq * static_cast<size_t>(blocks));
  piv_.resize(static_cast<size_t>(nb) * blocks);
  banded_.resize(static_cast<size_t>(blocks));
  with_size(nb, [&](auto K) {
#pragma omp parallel for schedule(static) if (blocks > 64)
    for (int c = 0; c < blocks; ++c) {
      const int band = known ? banded_[static_cast<size_t>(c)] : -1;
      banded_[static_cast<size_t>(c)] =
          factor<K.value>(J + sq * c, d, lu_.data() + sq * c, piv_.data() + static_cast<size_t>(nb) * c, nb, band);
    }
  });
}

void BlockLU::solve_in_place(double* x) const {
  const int nb = nb_, blocks = blocks_;
  const size_t sq = static_cast<size_t>(nb) * nb;
  with_size(nb, [&](auto K) {
#pragma omp parallel for schedule(static) if (blocks > 64)
    for (int c = 0; c < blocks; ++c)
      solve<K.value>(lu_.data() + sq * c, piv_.data() + static_cast<size_t>(nb) * c, x + static_cast<size_t>(nb) * c, nb,
                     banded_[static_cast<size_t>(c)] != 0);
  });
}

}  // namespace myxo
