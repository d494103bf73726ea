// Cantilever calibration of bending stiffness (thesis 2.2, "Analysis of results").
#include "myxo/calibration.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "myxo/forces.hpp"

namespace myxo {

namespace {

// Internal spring forces of one straight-along-x cell.
Positions spring_forces(const Population& pop, const Positions& r, const LinearSpring& ls,
                        const AngularSpring& as) {
  Positions F = Positions::Zero(r.rows(), r.cols());
  BodyAxes fr;  // springs do not read the axes
  const ForceContext ctx{pop, r, fr, nullptr};
  ls.add(ctx, 0, 1, F);
  as.add(ctx, 0, 1, F);
  return F;
}

}  // namespace

CantileverResult calibrate_bending(const CellParams& cell, double k_a) {
  if (cell.N < 3) throw std::invalid_argument("calibrate_bending: a cell needs N >= 3 particles to bend");
  if (!(k_a > 0)) throw std::invalid_argument("calibrate_bending: k_a must be > 0");
  const int N = cell.N;
  const double l0 = cell.l0(), span = cell.L - cell.W;
  // Before any work: a cell no longer than wide has no span to bend (the scenario reader then
  // names cell.length). Fuzzing found L = W with N = 98 taking 16 s (ASan) in 20 Newton steps of NaN.
  if (!(span > 0) || !std::isfinite(span) || !(cell.k_l > 0))
    throw std::runtime_error("calibrate_bending: the cell needs length > width and k_l > 0");
  Population pop;
  pop.resize(1, N);
  for (int i = 0; i < N; ++i) pop.r.row(i) = Eigen::Vector2d(i * l0, 0.0);
  const LinearSpring ls(cell.k_l, l0);
  const AngularSpring as(k_a);

  // A tip load small enough for the linear (small-deflection) regime: about 1e-4 of the span,
  // estimated from the continuum beam with B ~ k_a l0.
  const double force = 3.0 * k_a * l0 * 1e-4 / (span * span);
  // Particles 0 and 1 are clamped; unknowns are the other 2(N-2) coordinates.
  const int n = 2 * (N - 2);
  auto residual = [&](const Positions& r) {
    Positions F = spring_forces(pop, r, ls, as);
    F(N - 1, 1) += force;
    Eigen::VectorXd out(n);
    for (int i = 2; i < N; ++i) out.segment<2>(2 * (i - 2)) = F.row(i).transpose();
    return out;
  };
  Positions r = pop.r;
  const double h = 1e-6 * l0;
  for (int iter = 0; iter < 20; ++iter) {
    const Eigen::VectorXd g = residual(r);
    Eigen::MatrixXd J(n, n);
    for (int k = 0; k < n; ++k) {
      Positions rp = r, rm = r;
      rp(2 + k / 2, k % 2) += h;
      rm(2 + k / 2, k % 2) -= h;
      J.col(k) = (residual(rp) - residual(rm)) / (2 * h);
    }
    const Eigen::VectorXd dx = J.fullPivLu().solve(-g);
    for (int k = 0; k < n; ++k) r(2 + k / 2, k % 2) += dx[k];
    if (dx.lpNorm<Eigen::Infinity>() < 1e-12 * span) break;
  }
  const double dz = r(N - 1, 1);
  if (!(dz > 0)) throw std::runtime_error("calibrate_bending: cantilever did not deflect");
  return {force / dz * span * span * span / 3.0, force, dz};
}

double angular_stiffness_for_bending(const CellParams& cell, double B) {
  // B is proportional to k_a in the small-deflection regime: scale one calibration.
  const double ref = 1e-15;
  return B / calibrate_bending(cell, ref).B * ref;
}

}  // namespace myxo
