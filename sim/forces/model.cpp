#include "myxo/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace myxo {

Model::Model(const ModelParams& params)
    : p_(params),
      drag_(params.cell.zeta_t(), params.cell.zeta_n(), params.restriction.drag_ratio),
      contacts_(params.contacts) {
  const bool ch3 = p_.rules == Rules::Chapter3;
  const CellParams& c = p_.cell;
  auto linear = std::make_unique<LinearSpring>(c.k_l, c.l0());
  linear_ = linear.get();
  terms_.push_back(std::move(linear));
  if (c.N >= 3 && c.k_a > 0) {
    auto angular = std::make_unique<AngularSpring>(c.k_a, 0.1 * c.l0());
    angular_ = angular.get();
    terms_.push_back(std::move(angular));
  }
  if (c.engine == EngineKind::Distributed)
    terms_.push_back(std::make_unique<DistributedEngine>(c.F_e));
  else
    terms_.push_back(std::make_unique<RearEngine>(c.F_e));
  if (contacts_) {
    const double box = p_.domain.periodic ? p_.domain.side : 0.0;
    auto contact = std::make_unique<SegmentContact>(c.k_c, c.W, box, ch3, p_.parallel_contacts,
                                                    same_cell_gap(c.W, c.l0()));
    contact_ = contact.get();
    terms_.push_back(std::move(contact));
    if (p_.bending_limiter && !ch3 && c.N >= 3) {
      auto limiter = std::make_unique<BendingLimiter>(c.k_c, limiter_reach(c.W, c.l0()));
      limiter_ = limiter.get();
      terms_.push_back(std::move(limiter));
    }
  }
}

std::vector<std::string> Model::term_names() const {
  std::vector<std::string> names;
  for (const auto& t : terms_) names.push_back(t->name());
  return names;
}

void Model::prepare(const Population& pop, const Positions& r) {
  const auto n = r.rows();
  if (F_.rows() != n) {
    F_.resize(n, 2);
    frames_.t.resize(n, 2);
    frames_.n.resize(n, 2);
  }
  if (contacts_) grid_.build(pop, r, p_.cell.W, p_.domain.periodic ? p_.domain.side : 0.0);
  ++evaluations_;
}

void Model::accumulate(const Population& pop, const Positions& r, int first, int last) {
  const int N = pop.N;
  compute_frames(pop, r, first, last, frames_, p_.rules);
  F_.middleRows(static_cast<Eigen::Index>(first) * N, static_cast<Eigen::Index>(last - first) * N).setZero();
  const ForceContext ctx{pop, r, frames_, contacts_ ? &grid_ : nullptr};
  for (const auto& t : terms_) t->add(ctx, first, last, F_);
}

namespace {
constexpr int kBlock = 32;  // cells per work item
// Below this many blocks one thread does it all: a parallel region per evaluation costs more
// than it saves for small populations (and much more on a loaded machine).
constexpr int kMinParallelBlocks = 8;
}

void Model::velocity(const Population& pop, const Positions& r, Positions& v) {
  prepare(pop, r);
  if (v.rows() != r.rows()) v.resize(r.rows(), 2);
  const int cells = pop.cells(), N = pop.N;
  const int blocks = (cells + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) {
    const int first = b * kBlock, last = std::min(cells, first + kBlock);
    accumulate(pop, r, first, last);
    drag_.velocity(frames_, F_, first * N, last * N, v, &pop.restricted);
  }
}

std::vector<double> Model::segment_energy(const Population& pop, const Positions& r) {
  std::vector<double> out(static_cast<size_t>(pop.cells()) * (pop.N - 1), 0.0);
  if (!contact_) return out;
  prepare(pop, r);
  const ForceContext ctx{pop, r, frames_, &grid_};
  const int cells = pop.cells();
  const int blocks = (cells + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) contact_->segment_energy(ctx, b * kBlock, std::min(cells, (b + 1) * kBlock), out);
  return out;
}

std::string Model::dominant_term(const Population& pop, const Positions& r, int cell) {
  prepare(pop, r);
  compute_frames(pop, r, cell, cell + 1, frames_, p_.rules);
  const ForceContext ctx{pop, r, frames_, contacts_ ? &grid_ : nullptr};
  std::string best = "none";
  double best_f = -1;
  for (const auto& t : terms_) {
    Positions F = Positions::Zero(r.rows(), 2);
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
  const int blocks = (cells + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) accumulate(pop, r, b * kBlock, std::min(cells, (b + 1) * kBlock));
  F = F_;
}

void Model::engine_forces(const Population& pop, const Positions& r, Positions& F_engine) {
  prepare(pop, r);
  const int cells = pop.cells();
  compute_frames(pop, r, 0, cells, frames_, p_.rules);
  F_engine = Positions::Zero(r.rows(), 2);
  const ForceContext ctx{pop, r, frames_, contacts_ ? &grid_ : nullptr};
  for (size_t k = 0; k < terms_.size(); ++k)
    if (terms_[k]->engine()) terms_[k]->add(ctx, 0, cells, F_engine);
}

EnergyTerms Model::potential_energy(const Population& pop, const Positions& r) {
  const int cells = pop.cells();
  EnergyTerms e;
  e.linear = linear_->energy(pop, r, 0, cells);
  if (angular_) e.angular = angular_->energy(pop, r, 0, cells);
  if (contact_) {
    const std::vector<double> seg = segment_energy(pop, r);
    for (double x : seg) e.contact += x;  // fixed order: the same sum for any thread count
  }
  if (limiter_) e.limiter = limiter_->energy(pop, r, 0, cells);
  return e;
}

Model::Power Model::power(const Population& pop, const Positions& r) {
  prepare(pop, r);
  const auto n = r.rows();
  if (Fe_.rows() != n) {
    Fe_.resize(n, 2);
    Fc_.resize(n, 2);
    v_.resize(n, 2);
  }
  const int cells = pop.cells(), N = pop.N;
  const int blocks = (cells + kBlock - 1) / kBlock;
  std::vector<std::array<double, 3>> partial(static_cast<size_t>(blocks));
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) {
    const int first = b * kBlock, last = std::min(cells, first + kBlock);
    const Eigen::Index r0 = static_cast<Eigen::Index>(first) * N, rows = static_cast<Eigen::Index>(last - first) * N;
    compute_frames(pop, r, first, last, frames_, p_.rules);
    Fe_.middleRows(r0, rows).setZero();
    Fc_.middleRows(r0, rows).setZero();
    const ForceContext ctx{pop, r, frames_, contacts_ ? &grid_ : nullptr};
    for (size_t k = 0; k < terms_.size(); ++k) terms_[k]->add(ctx, first, last, terms_[k]->engine() ? Fe_ : Fc_);
    F_.middleRows(r0, rows) = Fe_.middleRows(r0, rows) + Fc_.middleRows(r0, rows);
    drag_.velocity(frames_, F_, first * N, last * N, v_, &pop.restricted);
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

bool Model::degenerate_geometry(const Population& pop, const Positions& r) const {
  const int N = pop.N;
  const double short2 = 0.01 * p_.cell.l0() * p_.cell.l0();  // (l0/10)^2
  const double c = std::cos(0.01), c2 = c * c;                // a bend within 0.01 rad of pi
  const Eigen::Index rows = r.rows();
  for (Eigen::Index a = 0; a + 1 < rows; ++a) {
    if ((a + 1) % N == 0) continue;  // the last particle of a cell
    const Eigen::RowVector2d l1 = r.row(a + 1) - r.row(a);
    const double n1 = l1.squaredNorm();
    if (n1 < short2) return true;  // (a non-finite state is not degenerate: the integrator rejects it)
    if ((a + 2) % N == 0) continue;    // no second segment in this cell
    const Eigen::RowVector2d l2 = r.row(a + 2) - r.row(a + 1);
    const double dot = l1.dot(l2);
    if (dot < 0 && dot * dot > c2 * n1 * l2.squaredNorm()) return true;
  }
  return false;
}

}  // namespace myxo
