// ROS34PW2 Rosenbrock-W method with a coloured finite-difference block Jacobian.
// Tableau: Rang & Angermann (2005), Table "ROS34PW2"; the same numbers as PETSc's
// TSROSWRA34PW2 (src/ts/impls/rosw/rosw.c). Implemented in the transformed form of
// Hairer & Wanner, Solving ODEs II, IV.7 (Eq. 7.25), which needs no J*v products:
//   (I/(h g) - J) U_i = f(y + sum_j a_ij U_j) + sum_j (c_ij / h) U_j,
//   y1 = y + sum_i m_i U_i,   err = sum_i (m_i - mhat_i) U_i,
// with a = alpha Gamma^-1, c = diag(Gamma)^-1 - Gamma^-1, m = b Gamma^-1.
#include "myxo/rosenbrock.hpp"

#include <omp.h>

#include <Eigen/LU>  // the tableau's Gamma^-1
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace myxo {

namespace {
constexpr int S = 4;
constexpr double g = 4.3586652150845900e-01;  // gamma_ii

struct Tableau {
  double a[S][S] = {}, c[S][S] = {}, m[S] = {}, e[S] = {}, alpha[S] = {};
  Tableau() {
    Eigen::Matrix4d A, G;
    A << 0, 0, 0, 0,                                          //
        8.7173304301691801e-01, 0, 0, 0,                      //
        8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0,  //
        0, 0, 1, 0;
    G << g, 0, 0, 0,                                                                   //
        -8.7173304301691801e-01, g, 0, 0,                                              //
        -9.0338057013044082e-01, 5.4180672388095326e-02, g, 0,                         //
        2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, g;
    Eigen::RowVector4d b, bhat;
    b << 2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, 4.3586652150845900e-01;
    bhat << 3.7810903145819369e-01, -9.6042292212423178e-02, 5.0000000000000000e-01, 2.1793326075422950e-01;
    const Eigen::Matrix4d Gi = G.inverse();  // lower triangular, well conditioned
    const Eigen::Matrix4d At = A * Gi;
    const Eigen::RowVector4d mt = b * Gi, mh = bhat * Gi;
    for (int i = 0; i < S; ++i) {
      alpha[i] = A.row(i).sum();
      m[i] = mt(i);
      e[i] = mt(i) - mh(i);
      for (int j = 0; j < i; ++j) {
        a[i][j] = At(i, j);
        c[i][j] = -Gi(i, j);
      }
    }
  }
};
const Tableau& tableau() {
  static const Tableau tab;
  return tab;
}
}  // namespace

Rosenbrock::Rosenbrock(double atol, double max_step, double initial_step, double min_step, int jacobian_max_age,
                       bool block_jacobian, bool block_coupling)
    : ctl_("Rosenbrock", atol, max_step, min_step, 3, /*predictive=*/true),
      jac_max_age_(std::max(1, jacobian_max_age)),
      explicit_(atol, max_step, initial_step, min_step),
      block_jacobian_(block_jacobian),
      block_coupling_(block_coupling) {
  h_ = std::min(initial_step, max_step);
}

double Rosenbrock::explicit_step(OdeSystem& sys, double& t, Positions& y, double h_max) {
  if (!was_explicit_) explicit_.reset();  // its last derivative (first same as last) is of an older state
  was_explicit_ = true;
  // h_ is the step proposal: the last explicit step's, or what set_next_step() asked for (the
  // driver's shorter retry after a move beyond W/4, a restore).
  explicit_.set_next_step(std::min(h_, ctl_.max_step()));
  const StepStats before = explicit_.stats();
  const auto count = [&] {
    const StepStats& now = explicit_.stats();
    stats_.accepted += now.accepted - before.accepted;
    stats_.rejected += now.rejected - before.rejected;
    stats_.rhs_evaluations += now.rhs_evaluations - before.rhs_evaluations;
  };
  try {
    const double h = explicit_.step(sys, t, y, h_max);
    count();
    ++stats_.explicit_steps;
    h_ = explicit_.next_step();  // the implicit steps resume from here (and grow 5x per step)
    jac_age_ = -1;               // the Jacobian belonged to the state before
    return h;
  } catch (const IntegrationError& e) {
    count();
    failed_row_ = explicit_.failed_row();
    throw IntegrationError(std::string("Rosenbrock, stepping a degenerate cell shape explicitly: ") + e.what());
  }
}

void Rosenbrock::compute_jacobian(OdeSystem& sys, double t, const Positions& y) {
  const int n = static_cast<int>(y.size());
  const int br = sys.block_rows();
  const int rows = static_cast<int>(y.rows());
  nb_ = (br > 0 && rows % br == 0) ? static_cast<int>(y.cols()) * br : n;  // a block: br rows x D columns
  blocks_ = n / nb_;
  if (J_.rows() != nb_ || J_.cols() != n) J_.resize(nb_, n);
  // Increment per block: sqrt(eps) times the block's coordinate scale (the
  // perturbation is then resolved to ~1e-8 relative to the distances in the block).
  const double sq = std::sqrt(std::numeric_limits<double>::epsilon());
  const double* y0 = y.data();
  std::vector<double> delta(static_cast<size_t>(n));
  for (int c = 0; c < blocks_; ++c) {
    double typ = 1e3 * ctl_.atol();
    for (int k = 0; k < nb_; ++k) typ = std::max(typ, std::abs(y0[c * nb_ + k]));
    for (int k = 0; k < nb_; ++k) {
      const int i = c * nb_ + k;
      const double yi = y0[i], yp = yi + sq * std::max(typ, std::abs(yi));
      delta[static_cast<size_t>(i)] = yp - yi;  // exactly representable increment
    }
  }
  // Forward and backward differences per entry: their mean where they agree within a factor 3
  // (smooth, or a kink such as a contact's onset: every straight N = 10 cell has its segments
  // i, i+2 exactly W apart), else the smaller one if they agree in sign, else 0 (minmod): across
  // a jump within an increment (a rule switching, a zero-length spring) one of them is ~ jump /
  // increment and the other the smooth side's derivative (docs/NUMERICS.md).
  // Within-block terms only (block_jacobian_): exact for them, since perturbing coordinate k of
  // every block at once then couples nothing across blocks. The whole rhs instead leaks the
  // contacts between blocks into the blocks: two cells touching at particles of the same index
  // are perturbed together, and the pair's stiffness cancels or turns positive (docs/NUMERICS.md).
  const bool local = block_jacobian_ && sys.block_rhs(y, fcell_);
  // Grouped differences (docs/NUMERICS.md "Grouped differences"): a block's row i reads rows
  // within R of it (block_reach), so coordinate d of rows g, g + stride, g + 2 stride, ...
  // (stride 2 R + 1) is perturbed at once, each column taking only the rows within R of its own:
  // the others depend on it not at all, and are exactly 0 as one column at a time gives them.
  const int D = static_cast<int>(y.cols()), rows_per_block = nb_ / D;
  const int reach = local ? sys.block_reach() : -1;
  const int stride = reach >= 0 ? std::min(rows_per_block, 2 * reach + 1) : rows_per_block;
  for (int g = 0; g < stride; ++g) {
    for (int d = 0; d < D; ++d) {
      for (int side = 0; side < 2; ++side) {
        ytmp_ = y;
        double* yp = ytmp_.data();
        for (int c = 0; c < blocks_; ++c)
          for (int j = g; j < rows_per_block; j += stride) {
            const int i = c * nb_ + j * D + d;
            yp[i] += (side ? -1 : 1) * delta[static_cast<size_t>(i)];
          }
        if (local) {
          sys.block_rhs(ytmp_, side ? fback_ : ftmp_);
        } else {
          sys.rhs(t, ytmp_, side ? fback_ : ftmp_);
          ++stats_.rhs_evaluations;
        }
      }
      const double *f1 = ftmp_.data(), *f0 = local ? fcell_.data() : f0_.data(), *fm = fback_.data();
      for (int j = g; j < rows_per_block; j += stride) {
        const int k = j * D + d;  // the column within its block
        // Rows of the block that can depend on column k: all, or those within R of row j.
        const int lo = reach >= 0 ? std::max(0, j - reach) * D : 0;
        const int hi = reach >= 0 ? std::min(rows_per_block, j + reach + 1) * D : nb_;
        for (int c = 0; c < blocks_; ++c) {
          const double inv = 1.0 / delta[static_cast<size_t>(c * nb_ + k)];
          double* Jc = &J_(0, c * nb_ + k);
          for (int i = 0; i < lo; ++i) Jc[i] = 0.0;
          for (int i = lo; i < hi; ++i) {
            const int q = c * nb_ + i;
            const double jf = (f1[q] - f0[q]) * inv, jb = (f0[q] - fm[q]) * inv;
            const double minmod = jf * jb <= 0 ? 0.0 : (std::abs(jf) < std::abs(jb) ? jf : jb);
            Jc[i] = std::abs(jf - jb) <= 0.5 * (std::abs(jf) + std::abs(jb)) ? 0.5 * (jf + jb) : minmod;
          }
          for (int i = hi; i < nb_; ++i) Jc[i] = 0.0;
        }
      }
    }
  }
  coupled_ = local && block_coupling_ && sys.add_block_coupling(y, J_);
  if (coupled_) ++stats_.rhs_evaluations;  // its broad phase
  ++jac_evals_;
  jac_age_ = 0;
  h_factored_ = 0;
}

void Rosenbrock::solve_stage(OdeSystem& sys, Positions& u) {
  if (!coupled_) {
    lu_.solve_in_place(u.data());
    return;
  }
  // Block Jacobi on (I/(h g) - J - Q) u = r: the blocks bound each contact mode (D74), so the
  // sweeps converge; a fixed count keeps one linear operator for all stages (a W-method).
  rstage_ = u;
  lu_.solve_in_place(u.data());
  for (int k = 0; k < kCouplingSweeps; ++k) {
    sys.block_residual(u, qstage_);
    u = rstage_ + qstage_;
    lu_.solve_in_place(u.data());
  }
}

void Rosenbrock::factorize(double h) {
  lu_.factorize(J_.data(), nb_, blocks_, 1.0 / (h * g), /*same_J=*/h_factored_ > 0);
  h_factored_ = h;
  ++factorizations_;
}

double Rosenbrock::step(OdeSystem& sys, double& t, Positions& y, double h_max) {
  const Tableau& T = tableau();
  const auto rows = y.rows();
  for (Positions* p : {&f0_, &ytmp_, &ftmp_, &fback_, &ynew_, &err_, &u_[0], &u_[1], &u_[2], &u_[3]})
    if (p->rows() != rows || p->cols() != y.cols()) p->resize(rows, y.cols());
  if (J_.cols() != y.size()) jac_age_ = -1;
  if (sys.degenerate(y)) return explicit_step(sys, t, y, h_max);
  was_explicit_ = false;

  sys.rhs(t, y, f0_);  // stage 1; reused by the Jacobian and by retries after a rejection
  ++stats_.rhs_evaluations;
  double h = ctl_.first_attempt(h_, h_max);
  for (;;) {
    ctl_.check_floor(h, h_max, t, failed_row_);
    if (jac_age_ < 0 || jac_age_ >= jac_max_age_) compute_jacobian(sys, t, y);
    if (h != h_factored_) factorize(h);
    const double inv_h = 1.0 / h;
    for (int i = 0; i < S; ++i) {
      Positions& u = u_[i];
      if (i == 0) {
        u = f0_;
      } else {
        ytmp_ = y;
        for (int j = 0; j < i; ++j) ytmp_ += T.a[i][j] * u_[j];
        sys.rhs(t + T.alpha[i] * h, ytmp_, u);
        ++stats_.rhs_evaluations;
        for (int j = 0; j < i; ++j) u += (T.c[i][j] * inv_h) * u_[j];
      }
      solve_stage(sys, u);
    }
    ynew_ = y;
    err_.setZero();
    for (int i = 0; i < S; ++i) {
      ynew_ += T.m[i] * u_[i];
      err_ += T.e[i] * u_[i];
    }
    if (ctl_.judge(err_, ynew_)) {
      h_ = ctl_.accept(h, stats_);
      ++jac_age_;
      t += h;
      y.swap(ynew_);
      return h;
    }
    // A non-finite estimate with an old Jacobian may be the Jacobian's fault: recompute it.
    // Finite rejections keep it, however large: on Movie 2.6 recomputing at err > 10 atol
    // doubled the rhs evaluations for the same accepted steps (docs/NUMERICS.md).
    if (jac_age_ > 0 && !ctl_.finite()) jac_age_ = -1;
    h = ctl_.reject(h, stats_);
  }
}

}  // namespace myxo
