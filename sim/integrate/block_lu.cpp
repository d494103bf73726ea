#include "myxo/block_lu.hpp"

#include <cmath>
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

// kN > 0: on a local copy, so that the compiler sees a small array of known size that nothing
// else can alias and vectorises the constant-count loops without run-time checks; the same
// operations on each element in the same order as at a run-time size.
template <int kN>
void factor(double* A, int* piv, int n_runtime) {
  if constexpr (kN > 0) {
    double M[kN * kN];
    for (int k = 0; k < kN * kN; ++k) M[k] = A[k];
    eliminate<kN>(M, piv, kN);
    for (int k = 0; k < kN * kN; ++k) A[k] = M[k];
  } else {
    eliminate<0>(A, piv, n_runtime);
  }
}

template <int kN>
void solve(const double* A, const int* piv, double* x, int n_runtime) {
  if constexpr (kN > 0) {
    double v[kN];
    for (int k = 0; k < kN; ++k) v[k] = x[k];
    substitute<kN>(A, piv, v, kN);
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

void BlockLU::factorize(const double* J, int nb, int blocks, double d) {
  nb_ = nb;
  blocks_ = blocks;
  const size_t sq = static_cast<size_t>(nb) * nb;
  lu_.resize(sq * static_cast<size_t>(blocks));
  piv_.resize(static_cast<size_t>(nb) * blocks);
  with_size(nb, [&](auto K) {
#pragma omp parallel for schedule(static) if (blocks > 64)
    for (int c = 0; c < blocks; ++c) {
      double* A = lu_.data() + sq * c;
      const double* Jc = J + sq * c;
      for (size_t k = 0; k < sq; ++k) A[k] = -Jc[k];
      for (int i = 0; i < nb; ++i) A[i + static_cast<size_t>(i) * nb] += d;
      factor<K.value>(A, piv_.data() + static_cast<size_t>(nb) * c, nb);
    }
  });
}

void BlockLU::solve_in_place(double* x) const {
  const int nb = nb_, blocks = blocks_;
  const size_t sq = static_cast<size_t>(nb) * nb;
  with_size(nb, [&](auto K) {
#pragma omp parallel for schedule(static) if (blocks > 64)
    for (int c = 0; c < blocks; ++c)
      solve<K.value>(lu_.data() + sq * c, piv_.data() + static_cast<size_t>(nb) * c, x + static_cast<size_t>(nb) * c, nb);
  });
}

}  // namespace myxo
