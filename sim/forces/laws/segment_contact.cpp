#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <type_traits>

#include "myxo/cell_blocks.hpp"
#include "myxo/cell_stiffness.hpp"
#include "myxo/laws/segment_contact.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/neighbour_list.hpp"
#include "myxo/segment.hpp"

namespace myxo {

int same_cell_gap(double W, double l0) {
  if (!(l0 > 0)) return 2;
  return std::max(2, 1 + static_cast<int>(std::ceil(W / l0 - 1e-9)));  // l0 = W within rounding: 2
}

// The energies' loop: each cell gathers the contacts of its own segments, so a pair is met once
// from each side, solved in the canonical order (lower segment id first) as in build_list.
template <int D, class Fn>
void SegmentContact::for_each_contact(const ForceContext& ctx, int c, Fn&& fn) const {
  using V = VecD<D>;
  const int N = ctx.pop.N, spc = N - 1;
  const double W2 = W_ * W_;
  for (int i = 0; i < spc; ++i) {
    const int s = c * spc + i;
    const int ps = c * N + i;
    ctx.grid->template for_each_candidate<D>(s, [&](int q) {
      const int cq = q / spc, j = q % spc;
      if (q == s || (cq == c && std::abs(i - j) < gap_)) return;  // neighbours along one cell
      const int pq = cq * N + j;
      const bool s_first = s < q;
      const int p1 = s_first ? ps : pq, p2 = s_first ? pq : ps;
      const V a1 = at<D>(ctx.r, p1), b1 = at<D>(ctx.r, p1 + 1);
      const V shift = periodic_shift<D>(a1, at<D>(ctx.r, p2), box_);
      const V a2 = at<D>(ctx.r, p2) + shift, b2 = at<D>(ctx.r, p2 + 1) + shift;
      const ClosestPointsD<D> cp = closest_points<D>(a1, b1, a2, b2);
      if (cp.dist2 >= W2) return;
      if (chapter3_ && !chapter3_keeps<D>(ctx, p1, (s_first ? i : j), p2, (s_first ? j : i), shift, cp.s, cp.t))
        return;
      fn(s, ps, s_first, cp, a1, b1, a2, b2);
    });
  }
}

namespace {
// Whether point x lies within W of an interior point (0 < u < 1) of segment [a, b].
template <int D>
bool touches_interior(const VecD<D>& x, const VecD<D>& a, const VecD<D>& b, double W) {
  const VecD<D> ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 <= 0) return false;
  const double u = (x - a).dot(ab) / l2;
  if (!(u > 0 && u < 1)) return false;
  return (a + u * ab - x).squaredNorm() < W * W;
}
}  // namespace

// The Chapter 3 rules (thesis 3.2, Fig 3.3), applied to a contact between segment 1 (first
// particle row p1, index i1 in its cell) and segment 2 (p2, i2; shifted by `shift` to the
// minimum image), closest at parameters s and t. Symmetric in the two segments, so both cells
// of a pair reach the same verdict.
template <int D>
bool SegmentContact::chapter3_keeps(const ForceContext& ctx, int p1, int i1, int p2, int i2, const VecD<D>& shift,
                                    double s, double t) const {
  using V = VecD<D>;
  const int N = ctx.pop.N, spc = N - 1;
  const bool same_cell = p1 / N == p2 / N;
  // Fig 3.3A: a contact at the P = 0 end of a segment other than the first is the same contact
  // as at the P = 1 end of the previous segment: count it once. Exception: that previous
  // segment is a near neighbour of the other segment (same cell), so the pair is never checked.
  if (s == 0 && i1 > 0 && !(same_cell && std::abs(i1 - 1 - i2) < gap_)) return false;
  if (t == 0 && i2 > 0 && !(same_cell && std::abs(i2 - 1 - i1) < gap_)) return false;
  // Fig 3.3B: an end-to-end contact is dropped when the same end also touches an interior
  // point of a segment adjacent to the other segment (that lateral contact separates the cells).
  const bool end1 = s == 0 || s == 1, end2 = t == 0 || t == 1;
  if (!(end1 && end2)) return true;
  const V x1 = at<D>(ctx.r, s == 0 ? p1 : p1 + 1);
  const V x2 = at<D>(ctx.r, t == 0 ? p2 : p2 + 1) + shift;
  for (int d : {-1, 1}) {
    const int j2 = i2 + d;  // neighbours of segment 2, in its cell
    if (j2 >= 0 && j2 < spc && !(same_cell && std::abs(j2 - i1) < gap_)) {
      const int q = p2 + d;
      if (touches_interior<D>(x1, at<D>(ctx.r, q) + shift, at<D>(ctx.r, q + 1) + shift, W_)) return false;
    }
    const int j1 = i1 + d;  // neighbours of segment 1
    if (j1 >= 0 && j1 < spc && !(same_cell && std::abs(j1 - i2) < gap_)) {
      const int q = p1 + d;
      if (touches_interior<D>(x2, at<D>(ctx.r, q), at<D>(ctx.r, q + 1), W_)) return false;
    }
  }
  return true;
}

namespace {
constexpr int kBlock = 8;  // cells per work item of the list's build: small, dealt round-robin (below)
// Parallel from the same population size as the Model's loops (cell_blocks.hpp): 256 cells.
constexpr int kMinListBlocks = kMinParallelBlocks * kCellsPerBlock / kBlock;
}  // namespace

// The narrow phase: every pair solved once (from the side the broad phase visits it from), in
// its canonical order (lower segment id first), with exactly the geometry and force both cells
// computed before (D40). Each segment's list holds the pairs it found; rev the others.
// The Verlet list files a pair under its lower id, so low-id blocks solve most pairs (cell c
// owns its pairs with higher ids, ~ 1 - c / cells of them): a split into halves gave the first
// of two threads 63% of this loop on Movie 2.6. Small blocks dealt round-robin balance it
// (thread_balance.py counts each thread's share, which needs a fixed assignment: not dynamic);
// each block writes only its own list, so the result is the same whichever thread solves it.
template <int D, bool kInterval>
void SegmentContact::build_list(const ForceContext& ctx, ContactList& L) const {
  using V = VecD<D>;
  const int N = ctx.pop.N, spc = N - 1, cells = ctx.pop.cells(), nseg = cells * spc;
  const int blocks = block_count(cells, kBlock);
  const double W2 = W_ * W_, reach = W_ * NeighbourGrid::kMargin;
  L.block.resize(static_cast<size_t>(blocks));
  L.own_begin.resize(static_cast<size_t>(nseg));
  L.own_end.resize(static_cast<size_t>(nseg));
  L.rev_start.assign(static_cast<size_t>(nseg) + 1, 0);
  L.rev_fill.assign(static_cast<size_t>(nseg), 0);
#pragma omp parallel for schedule(static, 1) if (blocks >= kMinListBlocks)
  for (int b = 0; b < blocks; ++b) {
    std::vector<Contact>& out = L.block[static_cast<size_t>(b)];
    out.clear();
    for (int c = b * kBlock; c < std::min(cells, (b + 1) * kBlock); ++c) {
      for (int i = 0; i < spc; ++i) {
        const int s = c * spc + i;
        const int own_row = c * N + i;
        const size_t begin = out.size();
        // Candidate y (first particle row py) of s: solved if it is a contact. above: y > s is
        // known (the Verlet list's partners), so s is segment 1 without a test.
        const auto solve = [&](int y, int py, auto above) {
          const int cy = py - y, iy = y - cy * spc;  // (row = segment + cell: p = c N + i, s = c (N - 1) + i)
          if ((!above && y == s) || (cy == c && std::abs(i - iy) < gap_)) return;  // neighbours along one cell
          // The pair in its canonical order: the lower segment id is segment 1.
          const bool s_lo = above || s < y;
          const int lo = s_lo ? s : y, hi = s_lo ? y : s;
          const int ps = s_lo ? own_row : py, pq = s_lo ? py : own_row;
          const int i1 = s_lo ? i : iy, j = s_lo ? iy : i;
          const V a1 = at<D>(ctx.r, ps), b1 = at<D>(ctx.r, ps + 1);
          const V shift = periodic_shift<D>(a1, at<D>(ctx.r, pq), box_);
          const V a2 = at<D>(ctx.r, pq) + shift, b2 = at<D>(ctx.r, pq + 1) + shift;
          // Bounding boxes grown by W (with the grid's margin): a pair closer than W always
          // overlaps, so this only skips the candidates a Verlet list's skin adds.
          if (boxes_farther_than<D>(a1, b1, a2, b2, reach)) return;
          const ClosestPointsD<D> cp = closest_points<D>(a1, b1, a2, b2);
          if (cp.dist2 >= W2) return;
          if (chapter3_ && !chapter3_keeps<D>(ctx, ps, i1, pq, j, shift, cp.s, cp.t)) return;
          const double d = std::sqrt(cp.dist2);  // the force's magnitude is k^c (W - d) in both rules
          double ws = cp.s, wq = cp.t, dl = d;
          V line = cp.d;  // the line the force acts along, from segment 2 to segment 1
          if constexpr (kInterval) {
            const ContactPointsD<D> ip = interval_contact<D>(a1, b1, a2, b2, cp);
            ws = ip.s;
            wq = ip.t;
            line = ip.d;
            dl = ip.d.norm();
          }
          V dir;
          if (dl > 1e-6 * W_) {
            dir = line / dl;
          } else {  // coincident: push along the normal of the first segment
            const V u = b1 - a1;
            const double lu = u.norm();
            if constexpr (D == 2) {
              dir = lu > 0 ? Eigen::Vector2d(-u.y() / lu, u.x() / lu) : Eigen::Vector2d(1, 0);
            } else {  // 3D: the horizontal normal z x u of the first segment, else x (D27)
              const Eigen::Vector3d n(-u.y(), u.x(), 0.0);
              const double ln = n.norm();
              dir = ln > 1e-12 * lu && lu > 0 ? Eigen::Vector3d(n / ln) : Eigen::Vector3d(1, 0, 0);
            }
          }
          const V f = (k_ * (W_ - d)) * dir;  // on segment 1, away from segment 2
          Contact ct{lo, hi, ws, wq, {0, 0, 0}};
          for (int k = 0; k < D; ++k) ct.f[k] = f[k];
          out.push_back(ct);
        };
        if (ctx.list && ctx.list->has_pairs()) {
          for (const NeighbourList::Partner* p = ctx.list->begin(s); p != ctx.list->end(s); ++p)
            solve(p->q, p->row, std::true_type{});
        } else {
          ctx.grid->template for_each_candidate_once<D>(
              s, [&](int y) { solve(y, ctx.pop.segment_row(y), std::false_type{}); });
        }
        L.own_begin[static_cast<size_t>(s)] = static_cast<int>(begin);
        L.own_end[static_cast<size_t>(s)] = static_cast<int>(out.size());
        for (size_t k = begin; k < out.size(); ++k) {
#pragma omp atomic
          ++L.rev_start[static_cast<size_t>(out[k].s == s ? out[k].q : out[k].s) + 1];
        }
      }
    }
  }
  for (int x = 0; x < nseg; ++x) L.rev_start[static_cast<size_t>(x) + 1] += L.rev_start[static_cast<size_t>(x)];
  L.rev.resize(static_cast<size_t>(L.rev_start.back()));
#pragma omp parallel for schedule(static) if (blocks >= kMinListBlocks)
  for (int b = 0; b < blocks; ++b) {
    const std::vector<Contact>& own = L.block[static_cast<size_t>(b)];
    for (int s = b * kBlock * spc; s < std::min(cells, (b + 1) * kBlock) * spc; ++s) {
      for (int k = L.own_begin[static_cast<size_t>(s)]; k < L.own_end[static_cast<size_t>(s)]; ++k) {
        const Contact& ct = own[static_cast<size_t>(k)];
        const size_t other = static_cast<size_t>(ct.s == s ? ct.q : ct.s);
        int slot;
#pragma omp atomic capture
        slot = L.rev_fill[other]++;
        L.rev[static_cast<size_t>(L.rev_start[other] + slot)] = &ct;  // any order: sorted in apply
      }
    }
  }
  L.built_for = ctx.r.data();
  L.rows = ctx.r.rows();
}

// Per segment x of cells [first, last), its contacts in ascending order of the other segment's
// id (D40; the ids are distinct, so the order is total). Most segments have none or one; the few
// others are sorted by insertion (std::sort's call cost dominated these short lists).
template <class Fn>
void SegmentContact::for_each_sorted(const ContactList& L, int N, int first, int last, Fn&& fn) const {
  const int spc = N - 1;
  struct Item {
    int key;
    const Contact* ct;
  };
  std::vector<Item> items;
  for (int c = first; c < last; ++c) {
    const std::vector<Contact>& own = L.block[static_cast<size_t>(c / kBlock)];
    for (int i = 0; i < spc; ++i) {
      const int x = c * spc + i, px = c * N + i;
      const int r0 = L.rev_start[static_cast<size_t>(x)], r1 = L.rev_start[static_cast<size_t>(x) + 1];
      const int o0 = L.own_begin[static_cast<size_t>(x)], o1 = L.own_end[static_cast<size_t>(x)];
      const int n = (r1 - r0) + (o1 - o0);
      if (n == 0) continue;
      if (n == 1) {
        const Contact* ct = r1 > r0 ? L.rev[static_cast<size_t>(r0)] : &own[static_cast<size_t>(o0)];
        fn(x, px, *ct, ct->s == x);
        continue;
      }
      items.clear();
      const auto push = [&](const Contact* ct) {
        Item it{ct->s == x ? ct->q : ct->s, ct};
        size_t k = items.size();
        items.push_back(it);
        for (; k > 0 && items[k - 1].key > it.key; --k) items[k] = items[k - 1];
        items[k] = it;
      };
      for (int k = r0; k < r1; ++k) push(L.rev[static_cast<size_t>(k)]);
      for (int k = o0; k < o1; ++k) push(&own[static_cast<size_t>(k)]);
      for (const Item& it : items) fn(x, px, *it.ct, it.ct->s == x);
    }
  }
}

// Adds the listed contacts to the rows of cells [first, last): per segment, its contacts in
// ascending order of the other segment's id (D40), the lower end's row first as before.
template <int D>
void SegmentContact::apply(const ForceContext& ctx, const ContactList& L, int first, int last, Positions& F) const {
  using V = VecD<D>;
  for_each_sorted(L, ctx.pop.N, first, last, [&](int, int px, const Contact& ct, bool is_s) {
    V f;
    for (int k = 0; k < D; ++k) f[k] = ct.f[k];
    if (is_s) {
      at<D>(F, px) += (1 - ct.w_s) * f;
      at<D>(F, px + 1) += ct.w_s * f;
    } else {
      at<D>(F, px) -= (1 - ct.w_q) * f;
      at<D>(F, px + 1) -= ct.w_q * f;
    }
  });
}

void SegmentContact::prepare(const ForceContext& ctx) {
  with_dim(ctx.r.cols(), [&](auto D) {
    if (interval_)
      build_list<D.value, true>(ctx, list_);
    else
      build_list<D.value, false>(ctx, list_);
  });
}

const SegmentContact::ContactList& SegmentContact::list_at(const ForceContext& ctx, ContactList& local) const {
  if (list_.built_for == ctx.r.data() && list_.rows == ctx.r.rows()) return list_;
  with_dim(ctx.r.cols(), [&](auto D) {  // used without prepare(): the whole population's list
    if (interval_)
      build_list<D.value, true>(ctx, local);
    else
      build_list<D.value, false>(ctx, local);
  });
  return local;
}

void SegmentContact::add(const ForceContext& ctx, int first, int last, Positions& F) const {
  ContactList local;
  const ContactList& L = list_at(ctx, local);
  with_dim(ctx.r.cols(), [&](auto D) { apply<D.value>(ctx, L, first, last, F); });
}

bool SegmentContact::add_cell_stiffness(const ForceContext& ctx, int first, int last, CellStiffness& K) const {
  ContactList local;
  const ContactList& L = list_at(ctx, local);
  const int N = ctx.pop.N, D = static_cast<int>(ctx.r.cols());
  for_each_sorted(L, N, first, last, [&](int, int px, const Contact& ct, bool is_s) {
    double f2 = 0;
    for (int k = 0; k < D; ++k) f2 += ct.f[k] * ct.f[k];
    if (!(f2 > 0)) return;
    const double inv = 1.0 / std::sqrt(f2);
    const double n[3] = {ct.f[0] * inv, ct.f[1] * inv, D == 3 ? ct.f[2] * inv : 0.0};
    const int y = is_s ? ct.q : ct.s;  // the other segment
    K.add_pair(px, is_s ? ct.w_s : ct.w_q, ctx.pop.segment_row(y), is_s ? ct.w_q : ct.w_s, k_, n);
  });
  return true;
}

bool SegmentContact::segment_energy(const ForceContext& ctx, int first, int last, std::vector<double>& out) const {
  with_dim(ctx.r.cols(), [&](auto D) {
    for (int c = first; c < last; ++c) {
      for_each_contact<D.value>(ctx, c, [&](int s, int, bool, const auto& cp, const auto&, const auto&, const auto&,
                                            const auto&) {
        const double overlap = W_ - std::sqrt(cp.dist2);
        out[s] += 0.25 * k_ * overlap * overlap;  // half of (1/2) k^c (W - d)^2
      });
    }
  });
  return true;
}

std::optional<double> SegmentContact::energy(const ForceContext& ctx, int first, int last) const {
  std::vector<double> seg(static_cast<size_t>(ctx.pop.cells()) * (ctx.pop.N - 1), 0.0);
  segment_energy(ctx, first, last, seg);
  double e = 0;
  for (double x : seg) e += x;  // fixed order
  return e;
}

namespace {
struct Law final : ForceLaw {
  const char* name() const override { return "SegmentContact"; }
  std::vector<Key<ModelParams>> keys() const override {
    return {
        real_key<ModelParams>("cell.k_contact", unit::N_per_m, Range::positive(),
                              [](ModelParams& m) -> double& { return m.cell.k_c; }, "Table 2.1, 3.2, 4.2",
                              "collision stiffness k^c (also the bending limiter's)"),
        bool_key<ModelParams>("contacts.enabled", [](ModelParams& m) -> bool& { return m.contacts; }, "2.2",
                              "segment-segment collisions between and within cells"),
        choice_key<ModelParams>(
            "contacts.parallel", {"thesis", "interval"},
            [](const ModelParams& m) { return m.parallel_contacts == ParallelContacts::Interval ? "interval" : "thesis"; },
            [](ModelParams& m, const std::string& v) {
              m.parallel_contacts = v == "interval" ? ParallelContacts::Interval : ParallelContacts::Thesis;
            },
            "", "where the force acts on nearly parallel segments (docs/MODEL.md D20)"),
    };
  }
  bool needed(const ModelParams& m) const override { return m.contacts; }
  std::unique_ptr<ForceTerm> make(const ModelParams& m) const override {
    const CellParams& c = m.cell;
    return std::make_unique<SegmentContact>(c.k_c, c.W, m.domain.periodic ? m.domain.side : 0.0,
                                            m.rules == Rules::Chapter3, m.parallel_contacts,
                                            same_cell_gap(c.W, c.l0()));
  }
};
}  // namespace

const ForceLaw& segment_contact_law() {
  static const Law law;
  return law;
}

}  // namespace myxo
