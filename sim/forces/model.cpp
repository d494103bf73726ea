#include "myxo/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "myxo/cell_blocks.hpp"

namespace myxo {

Model::Model(const ModelParams& params)
    : p_(params), drag_(params.cell.zeta_t(), params.cell.zeta_n(), params.restriction.drag_ratio) {
  for (const ForceLaw* law : force_laws()) {
    if (!law->needed(p_)) continue;
    std::unique_ptr<ForceTerm> term = law->make(p_);
    if (!term) continue;  // a mobility rule (LateralRestriction)
    if (term->needs_grid()) {
      if (!term->own_broad_phase()) {
        grid_needed_ = true;
        grid_reach_ = std::max(grid_reach_, term->reach());
      }
      if (term->uses_pairs()) {
        pairs_needed_ = true;
        pair_gap_ = pair_gap_ > 0 ? std::min(pair_gap_, term->pair_gap()) : term->pair_gap();
      }
      between_cells_.push_back(term.get());  // only the terms that read a broad phase act between cells
    } else if (cell_reach_ >= 0) {
      const int reach = term->chain_reach();
      cell_reach_ = reach < 0 ? -1 : std::max(cell_reach_, reach);
    }
    if (!biofilm_term_ && term->biofilm()) biofilm_term_ = term.get();
    terms_.push_back(std::move(term));
  }
}

std::vector<std::string> Model::term_names() const {
  std::vector<std::string> names;
  for (const auto& t : terms_) names.push_back(t->name());
  return names;
}

void Model::size_buffers(const Positions& r) {
  const auto n = r.rows(), d = r.cols();
  if (F_.rows() == n && F_.cols() == d) return;
  F_.resize(n, d);
  axes_.t.resize(n, d);
  axes_.n.resize(n, d);
  axes_.b.resize(d == 3 ? n : 0, d);
}

void Model::prepare(const Population& pop, const Positions& r) {
  size_buffers(r);
  if (grid_needed_)
    list_.update(pop, r, grid_reach_, p_.domain.periodic ? p_.domain.side : 0.0, pairs_needed_, std::max(1, pair_gap_));
  const ForceContext ctx = context(pop, r);
  for (const auto& t : terms_) t->prepare(ctx);
  last_valid_ = false;  // F_ and axes_ are about to be overwritten
  ++evaluations_;
}

void Model::accumulate(const Population& pop, const Positions& r, int first, int last, bool within_cells) {
  const int N = pop.N;
  compute_body_axes(pop, r, first, last, axes_, p_.rules);
  F_.middleRows(static_cast<Eigen::Index>(first) * N, static_cast<Eigen::Index>(last - first) * N).setZero();
  ForceContext ctx = context(pop, r);
  if (within_cells) {  // no term within cells reads the broad phase
    ctx.grid = nullptr;
    ctx.list = nullptr;
  }
  for (const auto& t : terms_)
    if (!within_cells || !t->needs_grid()) t->add(ctx, first, last, F_);
}

// The parallel loops below take work items of kCellsPerBlock cells; below kMinParallelBlocks of
// them one thread does it all: a parallel region per evaluation costs more than it saves for small
// populations (and much more on a loaded machine). Both from cell_blocks.hpp, which the parallel
// searches share.

void Model::drift(const Population& pop, const Positions& r, Positions& v, bool within_cells) {
  if (v.rows() != r.rows() || v.cols() != r.cols()) v.resize(r.rows(), r.cols());
  const int cells = pop.cells(), N = pop.N;
  const int blocks = block_count(cells);
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) {
    const int first = b * kCellsPerBlock, last = std::min(cells, first + kCellsPerBlock);
    accumulate(pop, r, first, last, within_cells);
    drag_.velocity(axes_, F_, first * N, last * N, v, &pop.restricted);
  }
}

void Model::velocity(const Population& pop, const Positions& r, Positions& v) {
  prepare(pop, r);
  drift(pop, r, v, false);
  if (remember_) {
    last_r_ = r;
    last_ke_ = pop.ke;
    last_valid_ = true;
  }
}

bool Model::cell_velocity(const Population& pop, const Positions& r, Positions& v) {
  if (biofilm_term_) {  // 3D: the membership of the last whole evaluation, held (header)
    const std::vector<uint8_t>* in = biofilm_term_->biofilm();
    if (!in || in->size() != static_cast<size_t>(r.rows())) return false;
  }
  size_buffers(r);
  last_valid_ = false;  // F_ and axes_ are about to be overwritten
  drift(pop, r, v, true);
  return true;
}

bool Model::add_cell_stiffness(const Population& pop, const Positions& r, Eigen::MatrixXd& J) {
  if (between_cells_.empty()) return false;
  prepare(pop, r);
  const ForceContext ctx = context(pop, r);
  const int cells = pop.cells();
  const int blocks = block_count(cells);
  couplings_.resize(static_cast<size_t>(blocks));
  bool any = false;
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks) reduction(|| : any)
  for (int b = 0; b < blocks; ++b) {
    const int first = b * kCellsPerBlock, last = std::min(cells, first + kCellsPerBlock);
    compute_body_axes(pop, r, first, last, axes_, p_.rules);
    std::vector<PairCoupling>& pairs = couplings_[static_cast<size_t>(b)];
    pairs.clear();
    CellStiffness K(J, pop.N, static_cast<int>(r.cols()), axes_, drag_, &pop.restricted, &pairs);
    for (const ForceTerm* t : between_cells_) any = t->add_cell_stiffness(ctx, first, last, K) || any;
  }
  return any;
}

void Model::contact_residual(const Population& pop, const Positions& U, Positions& out) const {
  if (out.rows() != U.rows() || out.cols() != U.cols()) out.resize(U.rows(), U.cols());
  const int D = static_cast<int>(U.cols()), N = pop.N, cells = pop.cells();
  const int blocks = static_cast<int>(couplings_.size());
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) {
    const Eigen::Index r0 = static_cast<Eigen::Index>(b) * kCellsPerBlock * N;
    const Eigen::Index rows = static_cast<Eigen::Index>(std::min(cells, (b + 1) * kCellsPerBlock) - b * kCellsPerBlock) * N;
    out.middleRows(r0, rows).setZero();
    for (const PairCoupling& pc : couplings_[static_cast<size_t>(b)]) {  // in the fixed order they were added
      const double* ux0 = U.data() + static_cast<Eigen::Index>(pc.px) * D;
      const double* uy0 = U.data() + static_cast<Eigen::Index>(pc.py) * D;
      double s = 0;  // n . (u_x + u_y)
      for (int k = 0; k < D; ++k)
        s += pc.n[k] * ((1 - pc.wx) * ux0[k] + pc.wx * ux0[D + k] + (1 - pc.wy) * uy0[k] + pc.wy * uy0[D + k]);
      const double w[2] = {1 - pc.wx, pc.wx};
      for (int a = 0; a < 2; ++a) {
        double* o = out.data() + static_cast<Eigen::Index>(pc.px + a) * D;
        for (int k = 0; k < D; ++k) o[k] += pc.k * w[a] * s * pc.mn[a][k];
      }
    }
  }
}

bool Model::last_forces(const Population& pop, const Positions& r, Positions& F) const {
  if (!last_valid_ || last_r_.rows() != r.rows() || last_r_.cols() != r.cols() || last_ke_ != pop.ke) return false;
  if (std::memcmp(last_r_.data(), r.data(), sizeof(double) * static_cast<size_t>(r.size())) != 0) return false;
  F = F_;
  return true;
}

std::vector<double> Model::segment_energy(const Population& pop, const Positions& r) {
  std::vector<double> out(static_cast<size_t>(pop.cells()) * (pop.N - 1), 0.0);
  prepare(pop, r);
  const ForceContext ctx = context(pop, r);
  const int cells = pop.cells();
  const int blocks = block_count(cells);
  for (const auto& t : terms_) {
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
    for (int b = 0; b < blocks; ++b) t->segment_energy(ctx, b * kCellsPerBlock, std::min(cells, (b + 1) * kCellsPerBlock), out);
  }
  return out;
}

std::string Model::dominant_term(const Population& pop, const Positions& r, int cell) {
  prepare(pop, r);
  compute_body_axes(pop, r, cell, cell + 1, axes_, p_.rules);
  const ForceContext ctx = context(pop, r);
  std::string best = "none";
  double best_f = -1;
  for (const auto& t : terms_) {
    Positions F = Positions::Zero(r.rows(), r.cols());
    t->add(ctx, cell, cell + 1, F);
    const auto rows = F.middleRows(static_cast<Eigen::Index>(cell) * pop.N, pop.N);
    if (!rows.allFinite()) return t->name() + " (non-finite pN)";  // the first non-finite term is the culprit
    const double f = rows.rowwise().norm().maxCoeff();
    if (f > best_f) {
      best_f = f;
      best = t->name() + " (" + std::to_string(f * 1e12) + " pN)";
    }
  }
  return best;
}

void Model::forces(const Population& pop, const Positions& r, Positions& F) {
  prepare(pop, r);
  const int cells = pop.cells();
  const int blocks = block_count(cells);
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) accumulate(pop, r, b * kCellsPerBlock, std::min(cells, (b + 1) * kCellsPerBlock));
  F = F_;
}

void Model::engine_forces(const Population& pop, const Positions& r, Positions& F_engine) {
  prepare(pop, r);
  const int cells = pop.cells();
  compute_body_axes(pop, r, 0, cells, axes_, p_.rules);
  F_engine = Positions::Zero(r.rows(), r.cols());
  const ForceContext ctx = context(pop, r);
  for (size_t k = 0; k < terms_.size(); ++k)
    if (terms_[k]->engine()) terms_[k]->add(ctx, 0, cells, F_engine);
}

EnergyTerms Model::potential_energy(const Population& pop, const Positions& r) {
  prepare(pop, r);
  const ForceContext ctx = context(pop, r);
  EnergyTerms e;
  for (const auto& t : terms_)
    if (const auto E = t->energy(ctx, 0, pop.cells())) e.terms.emplace_back(t->name(), *E);
  return e;
}

Model::Power Model::power(const Population& pop, const Positions& r) {
  prepare(pop, r);
  const auto n = r.rows(), d = r.cols();
  if (Fe_.rows() != n || Fe_.cols() != d) {
    Fe_.resize(n, d);
    Fc_.resize(n, d);
    v_.resize(n, d);
  }
  const int cells = pop.cells(), N = pop.N;
  const int blocks = block_count(cells);
  std::vector<std::array<double, 3>> partial(static_cast<size_t>(blocks));
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) {
    const int first = b * kCellsPerBlock, last = std::min(cells, first + kCellsPerBlock);
    const Eigen::Index r0 = static_cast<Eigen::Index>(first) * N, rows = static_cast<Eigen::Index>(last - first) * N;
    compute_body_axes(pop, r, first, last, axes_, p_.rules);
    Fe_.middleRows(r0, rows).setZero();
    Fc_.middleRows(r0, rows).setZero();
    const ForceContext ctx = context(pop, r);
    for (size_t k = 0; k < terms_.size(); ++k) terms_[k]->add(ctx, first, last, terms_[k]->engine() ? Fe_ : Fc_);
    F_.middleRows(r0, rows) = Fe_.middleRows(r0, rows) + Fc_.middleRows(r0, rows);
    drag_.velocity(axes_, F_, first * N, last * N, v_, &pop.restricted);
    std::array<double, 3> s{0, 0, 0};
    for (Eigen::Index p = r0; p < r0 + rows; ++p) {
      s[0] += Fe_.row(p).dot(v_.row(p));
      s[1] += F_.row(p).dot(v_.row(p));
      s[2] += Fc_.row(p).dot(v_.row(p));
    }
    partial[static_cast<size_t>(b)] = s;
  }
  Power out;
  for (const auto& s : partial) {  // block order: the same sum for any thread count
    out.engine += s[0];
    out.dissipated += s[1];
    out.conservative += s[2];
  }
  return out;
}

namespace {
template <int D>
bool degenerate(const Positions& r, int N, double l0) {
  const double short2 = 0.01 * l0 * l0;            // (l0/10)^2
  const double c = std::cos(0.01), c2 = c * c;      // a bend within 0.01 rad of pi
  const Eigen::Index rows = r.rows();
  for (Eigen::Index a = 0; a + 1 < rows; ++a) {
    if ((a + 1) % N == 0) continue;  // the last particle of a cell
    const VecD<D> l1 = at<D>(r, a + 1) - at<D>(r, a);
    const double n1 = l1.squaredNorm();
    if (n1 < short2) return true;  // (a non-finite state is not degenerate: the integrator rejects it)
    if ((a + 2) % N == 0) continue;    // no second segment in this cell
    const VecD<D> l2 = at<D>(r, a + 2) - at<D>(r, a + 1);
    const double dot = l1.dot(l2);
    if (dot < 0 && dot * dot > c2 * n1 * l2.squaredNorm()) return true;
  }
  return false;
}
}  // namespace

bool Model::degenerate_geometry(const Population& pop, const Positions& r) const {
  return with_dim(r.cols(), [&](auto D) { return degenerate<D.value>(r, pop.N, p_.cell.l0()); });
}

}  // namespace myxo
