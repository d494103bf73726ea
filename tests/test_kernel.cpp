// The force kernel (issue 12): contacts solved once per pair with both sides written, a broad
// phase whose bins do not follow one stretched segment, determinism for any thread count, and the
// lateral restriction's reuse of the last evaluation's forces.
#include <doctest/doctest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "myxo/forces.hpp"
#include "myxo/init.hpp"
#include "myxo/laws/guiding.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/neighbour_list.hpp"
#include "myxo/rng.hpp"
#include "myxo/segment.hpp"

using namespace myxo;

namespace {

const CellParams kCell;

// 150 Table 2.1 cells at Movie 2.6's density, every particle jittered by up to W/2 (so many
// segments overlap), then particle 5 of cell 0 moved `stretch` along x: two segments of that
// length cross the population, as in an integrator's trial stage.
Population crowd(double stretch, double box) {
  Rng rng(11);
  Population pop = init::random(kCell, 150, box > 0 ? box : std::sqrt(150 / 5e10), false, rng, box > 0);
  for (int p = 0; p < pop.particles(); ++p)
    for (int d = 0; d < 2; ++d) pop.r(p, d) += rng.uniform(-0.1, 0.1) * kCell.W;
  pop.r(5, 0) += stretch;
  return pop;
}

Positions contacts(const Population& pop, double box, double reach, const SegmentContact& sc) {
  NeighbourGrid grid;
  grid.build(pop, pop.r, reach, box);
  Positions F = Positions::Zero(pop.r.rows(), 2);
  BodyAxes ax;
  sc.add(ForceContext{pop, pop.r, ax, &grid}, 0, pop.cells(), F);
  return F;
}

// Every pair of segments (not neighbours along a cell), thesis rule, summed in the same order as
// the kernel (by segment, ascending other segment): an all-pairs reference written apart.
Positions brute_force(const Population& pop, double box) {
  const int N = pop.N, spc = N - 1, nseg = pop.cells() * spc;
  Positions F = Positions::Zero(pop.r.rows(), 2);
  for (int x = 0; x < nseg; ++x) {
    for (int y = 0; y < nseg; ++y) {
      const int cx = x / spc, i = x % spc, cy = y / spc, j = y % spc;
      if (x == y || (cx == cy && std::abs(i - j) < 2)) continue;
      const int s = std::min(x, y), q = std::max(x, y);
      const int ps = (s / spc) * N + s % spc, pq = (q / spc) * N + q % spc;
      const Eigen::Vector2d a1 = pop.r.row(ps), b1 = pop.r.row(ps + 1);
      const Eigen::Vector2d shift = periodic_shift<2>(a1, Eigen::Vector2d(pop.r.row(pq)), box);
      const Eigen::Vector2d a2 = Eigen::Vector2d(pop.r.row(pq)) + shift, b2 = Eigen::Vector2d(pop.r.row(pq + 1)) + shift;
      const ClosestPoints cp = closest_points(a1, b1, a2, b2);
      if (cp.dist2 >= kCell.W * kCell.W) continue;
      const double d = std::sqrt(cp.dist2);
      Eigen::Vector2d dir = cp.d / d;
      if (!(d > 1e-6 * kCell.W)) {  // crossing (the stretched segment does): the first segment's normal
        const Eigen::Vector2d u = b1 - a1;
        dir = Eigen::Vector2d(-u.y(), u.x()) / u.norm();
      }
      const Eigen::Vector2d f = (kCell.k_c * (kCell.W - d)) * dir;
      const int px = (x / spc) * N + x % spc;
      const double w = x == s ? cp.s : cp.t, sign = x == s ? 1 : -1;
      F.row(px) += sign * (1 - w) * f.transpose();
      F.row(px + 1) += sign * w * f.transpose();
    }
  }
  return F;
}

}  // namespace

TEST_CASE("a 40 um stretched segment: the grid's bins stay those of the unmoved population, 2 long segments") {
  const double box = std::sqrt(150 / 5e10);
  NeighbourGrid unmoved, moved;
  const Population p0 = crowd(0, box), p1 = crowd(40e-6, box);
  unmoved.build(p0, p0.r, kCell.W, box);
  moved.build(p1, p1.r, kCell.W, box);
  CHECK(unmoved.long_segments() == 0);
  CHECK(moved.long_segments() == 2);
  CHECK(moved.bins() == unmoved.bins());
  CHECK(moved.bins() > 100);
}

TEST_CASE("contact forces with a stretched segment: the grid equals all pairs, bit for bit and a brute force") {
  for (double box : {std::sqrt(150 / 5e10), 0.0}) {
    CAPTURE(box);
    const Population pop = crowd(40e-6, box);
    for (bool ch3 : {false, true}) {
      for (ParallelContacts rule : {ParallelContacts::Thesis, ParallelContacts::Interval}) {
        const SegmentContact sc(kCell.k_c, kCell.W, box, ch3, rule);
        const Positions grid = contacts(pop, box, kCell.W, sc);
        const Positions all = contacts(pop, box, 1.0, sc);  // reach 1 m: one bin, every pair a candidate
        CHECK((grid - all).cwiseAbs().maxCoeff() == 0);
        CHECK(grid.row(5).norm() > 1e-12);  // the moved particle's segments touch others
        CHECK(grid.row(4).norm() > 1e-12);
        if (!ch3 && rule == ParallelContacts::Thesis) {
          const Positions ref = brute_force(pop, box);
          CHECK((grid - ref).cwiseAbs().maxCoeff() <= 1e-9 * ref.cwiseAbs().maxCoeff());
          CHECK(ref.cwiseAbs().maxCoeff() > 1e-12);
        }
        Positions sum = Positions::Zero(1, 2);  // action = reaction: the contacts' forces cancel
        for (int p = 0; p < pop.particles(); ++p) sum += grid.row(p);
        CHECK(sum.norm() <= 1e-12 * grid.cwiseAbs().sum());
      }
    }
  }
}

// The contact forces through a Verlet list kept from an earlier update.
Positions contacts_listed(const Population& pop, const NeighbourList& list, const SegmentContact& sc) {
  Positions F = Positions::Zero(pop.r.rows(), 2);
  BodyAxes ax;
  sc.add(ForceContext{pop, pop.r, ax, &list.grid(), nullptr, &list}, 0, pop.cells(), F);
  return F;
}

TEST_CASE("Verlet list (D73): kept while every particle is within skin/2, the same contacts bit for bit; rebuilt beyond") {
  for (double box : {std::sqrt(150 / 5e10), 0.0}) {
    CAPTURE(box);
    Population pop = crowd(0, box);
    const double skin = NeighbourList::kDefaultSkin;
    NeighbourList list;
    const int gap = same_cell_gap(kCell.W, kCell.l0());  // the contacts' pairs, as the Model asks
    CHECK(list.update(pop, pop.r, kCell.W, box, true, gap));
    CHECK_FALSE(list.update(pop, pop.r, kCell.W, box, true, gap));
    // Every particle moved by just under skin/2 in a random direction: pairs 2 x 0.49 skin closer.
    Rng rng(5);
    for (int p = 0; p < pop.particles(); ++p) {
      const double a = rng.uniform(0, 2 * M_PI);
      pop.r(p, 0) += 0.49 * skin * std::cos(a);
      pop.r(p, 1) += 0.49 * skin * std::sin(a);
    }
    if (box > 0) pop.r.middleRows(0, pop.N).col(0).array() += box;  // a whole cell wrapped: no move
    CHECK_FALSE(list.update(pop, pop.r, kCell.W, box, true, gap));
    CHECK(list.builds() == 1);
    for (bool ch3 : {false, true}) {
      const SegmentContact sc(kCell.k_c, kCell.W, box, ch3);
      const Positions kept = contacts_listed(pop, list, sc), fresh = contacts(pop, box, kCell.W, sc);
      CHECK(fresh.cwiseAbs().maxCoeff() > 1e-12);
      CHECK((kept - fresh).cwiseAbs().maxCoeff() == 0);
      if (!ch3) {  // and a brute force over all pairs, written apart
        const Positions ref = brute_force(pop, box);
        CHECK((kept - ref).cwiseAbs().maxCoeff() <= 1e-9 * ref.cwiseAbs().maxCoeff());
      }
    }
    // The kept list has more candidates than the fresh grid's once-pairs, never fewer.
    NeighbourList tight(0.0);
    tight.update(pop, pop.r, kCell.W, box, true, gap);
    CHECK(list.pairs() > tight.pairs());
    // One particle at least 1.1 - 0.49 = 0.61 skin from where it was built: rebuilt.
    Population far = pop;
    far.r(17, 1) += 1.1 * skin;
    CHECK(list.update(far, far.r, kCell.W, box, true, gap));
    CHECK_FALSE(list.update(far, far.r, kCell.W, box, true, gap));
    CHECK(list.update(far, far.r, 2 * kCell.W, box, true, gap));  // another reach: rebuilt
    CHECK(list.update(far, far.r, 2 * kCell.W, box, true, 3));    // another same-cell gap: rebuilt
  }
}

TEST_CASE("Verlet list pairs: under their lower id, every pair within reach + skin at the build, none whose boxes are farther, no near neighbours along a cell") {
  for (double box : {std::sqrt(150 / 5e10), 0.0}) {
    for (int gap : {1, 2, 3}) {
      CAPTURE(box);
      CAPTURE(gap);
      const Population pop = crowd(0, box);
      const double skin = NeighbourList::kDefaultSkin, lim = kCell.W + skin;
      NeighbourList list;
      list.update(pop, pop.r, kCell.W, box, true, gap);
      const int spc = pop.N - 1, nseg = pop.cells() * spc;
      // Listed: each pair once, under its lower segment id (the narrow phase relies on it), with
      // the other's row.
      std::vector<std::vector<char>> listed(static_cast<size_t>(nseg), std::vector<char>(static_cast<size_t>(nseg), 0));
      for (int s = 0; s < nseg; ++s)
        for (const NeighbourList::Partner* p = list.begin(s); p != list.end(s); ++p) {
          CHECK(p->q > s);
          CHECK(p->row == pop.segment_row(p->q));
          CHECK(listed[static_cast<size_t>(std::min(s, p->q))][static_cast<size_t>(std::max(s, p->q))] == 0);
          listed[static_cast<size_t>(std::min(s, p->q))][static_cast<size_t>(std::max(s, p->q))] = 1;
        }
      // Against all pairs, written apart: listed when closer than W + skin, never when their
      // bounding boxes are farther apart than that along an axis (pairs within 1e-6 of the limit,
      // where rounding may decide, are not asserted), never when near along a cell.
      long expected = 0, near_cell = 0, extra = 0;
      for (int x = 0; x < nseg; ++x)
        for (int y = x + 1; y < nseg; ++y) {
          const bool same = x / spc == y / spc;
          const int px = pop.segment_row(x), py = pop.segment_row(y);
          const Eigen::Vector2d a1 = pop.r.row(px), b1 = pop.r.row(px + 1);
          const Eigen::Vector2d shift = periodic_shift<2>(a1, Eigen::Vector2d(pop.r.row(py)), box);
          const ClosestPoints cp = closest_points(a1, b1, Eigen::Vector2d(pop.r.row(py)) + shift,
                                                  Eigen::Vector2d(pop.r.row(py + 1)) + shift);
          const double d = std::sqrt(cp.dist2);
          const Eigen::Vector2d a2 = Eigen::Vector2d(pop.r.row(py)) + shift, b2 = Eigen::Vector2d(pop.r.row(py + 1)) + shift;
          double box_gap = 0;  // the largest gap between the two boxes along an axis
          for (int k = 0; k < 2; ++k)
            box_gap = std::max({box_gap, std::min(a2[k], b2[k]) - std::max(a1[k], b1[k]),
                                std::min(a1[k], b1[k]) - std::max(a2[k], b2[k])});
          if (std::abs(d - lim) < 1e-6 * lim || std::abs(box_gap - lim) < 1e-6 * lim) continue;
          const bool near_along = same && std::abs(x % spc - y % spc) < gap;
          const bool is_listed = listed[static_cast<size_t>(x)][static_cast<size_t>(y)] != 0;
          if (d < lim && !near_along) {
            ++expected;
            CHECK(is_listed);
          }
          if (near_along || box_gap > lim) CHECK_FALSE(is_listed);
          if (is_listed && d >= lim) ++extra;
          if (near_along) near_cell += d < lim;
        }
      CHECK(expected > 40);                   // the crowd has close pairs between cells too
      CHECK((gap == 1) == (near_cell == 0));  // and the gap does leave some out
      CHECK(extra > 0);                       // boxes, not distances: some listed pairs are farther
    }
  }
}

TEST_CASE("Verlet list pairs searched by 2 threads: the same partners, in the same order, as by 1") {
  const double box = std::sqrt(300 / 5e10);
  Rng rng(4);
  Population pop = init::random(kCell, 300, box, false, rng);  // 10 blocks of 32 cells: parallel
  for (int p = 0; p < pop.particles(); ++p) pop.r(p, 0) += rng.uniform(-0.5, 0.5) * kCell.W;
  std::vector<std::vector<std::pair<int, int>>> partners[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    NeighbourList list;
    list.update(pop, pop.r, kCell.W, box, true, 2);
    const int nseg = pop.cells() * (pop.N - 1);
    partners[t].resize(static_cast<size_t>(nseg));
    for (int s = 0; s < nseg; ++s)
      for (const NeighbourList::Partner* p = list.begin(s); p != list.end(s); ++p)
        partners[t][static_cast<size_t>(s)].emplace_back(p->q, p->row);
  }
  size_t pairs = 0;
  for (const auto& l : partners[0]) pairs += l.size();
  CHECK(pairs > 1000);
  CHECK(partners[0] == partners[1]);
}

TEST_CASE("Model with a kept Verlet list: contacts and head-tail adhesion bit for bit those of a fresh Model") {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = std::sqrt(300 / 5e10);
  m.law_values["guiding.head_tail_adhesion"] = 1;  // pairs seen by the guiding search too
  m.law_values["guiding.max_force"] = 200e-12;
  m.law_values["guiding.distance"] = 0.25e-6;
  Rng rng(8);
  Population pop = init::random(m.cell, 300, m.domain.side, false, rng);
  for (int p = 0; p < pop.particles(); ++p) pop.r(p, 0) += rng.uniform(-0.5, 0.5) * m.cell.W;
  Model kept(m);
  Positions F0, F1, F2;
  kept.forces(pop, pop.r, F0);  // the list is built here
  for (int p = 0; p < pop.particles(); ++p) pop.r(p, 1) += rng.uniform(-0.45, 0.45) * NeighbourList::kDefaultSkin;
  kept.forces(pop, pop.r, F1);  // kept: no particle moved skin/2
  Model fresh(m);
  fresh.forces(pop, pop.r, F2);
  CHECK((F1 - F0).cwiseAbs().maxCoeff() > 0);
  CHECK((F1 - F2).cwiseAbs().maxCoeff() == 0);
  // The guiding term does act here (else the test would say nothing about its order).
  ModelParams no = m;
  no.law_values["guiding.head_tail_adhesion"] = 0;
  Model unguided(no);
  Positions Fu;
  unguided.forces(pop, pop.r, Fu);
  CHECK((F2 - Fu).cwiseAbs().maxCoeff() > 1e-12);
}

TEST_CASE("NeighbourGrid over members only: every member pair within reach is found, no other segment") {
  for (double box : {std::sqrt(150 / 5e10), 0.0}) {
    CAPTURE(box);
    Population pop = crowd(0, box);
    pop.r(0, 0) += 40e-6;  // particle 0 of cell 0: its end segment 0, a member, crosses the population
    const std::vector<int> ends = end_segments(pop);
    const int spc = pop.N - 1;
    REQUIRE(ends.size() == static_cast<size_t>(2 * pop.cells()));
    const double reach = 0.75e-6;
    NeighbourGrid grid;
    grid.build(pop, pop.r, reach, box, &ends);
    CHECK(grid.long_segments() == 1);  // the stretched member; the bins are the others'
    std::vector<char> member(static_cast<size_t>(pop.cells() * spc), 0);
    for (int s : ends) member[static_cast<size_t>(s)] = 1;
    int pairs = 0;
    for (int s : ends) {
      std::vector<int> found;
      grid.for_each_candidate<2>(s, [&](int q) { found.push_back(q); });
      for (int q : found) CHECK(member[static_cast<size_t>(q)] == 1);
      const int ps = s + s / spc;
      for (int q : ends) {  // brute force: the members' closest points
        const int pq = q + q / spc;
        const Eigen::Vector2d a1 = pop.r.row(ps), b1 = pop.r.row(ps + 1);
        const Eigen::Vector2d shift = periodic_shift<2>(a1, Eigen::Vector2d(pop.r.row(pq)), box);
        const ClosestPoints cp = closest_points(a1, b1, Eigen::Vector2d(pop.r.row(pq)) + shift,
                                                Eigen::Vector2d(pop.r.row(pq + 1)) + shift);
        if (q == s || cp.dist2 >= reach * reach) continue;
        ++pairs;
        CHECK(std::find(found.begin(), found.end(), q) != found.end());
      }
    }
    CHECK(pairs > 20);  // the test sees pairs, the stretched member's among them
  }
}

namespace {

// Head-to-tail adhesion between every head and every tail segment, poles only (D78), written apart
// from laws/guiding.cpp: per cell, its head's partners then its tail's, each in ascending segment id.
Positions adhesion_brute_force(const Population& pop, const GuidingGeometry& g) {
  const int N = pop.N, spc = N - 1;
  Positions F = Positions::Zero(pop.r.rows(), 2);
  const auto pair_force = [&](int ch, int ct, double& s, double& u) -> Eigen::Vector2d {
    const int h = ch * N + head_segment(pop, ch), t = ct * N + tail_segment(pop, ct);
    const Eigen::Vector2d a1 = pop.r.row(h), b1 = pop.r.row(h + 1);
    const Eigen::Vector2d shift = periodic_shift<2>(a1, Eigen::Vector2d(pop.r.row(t)), g.box);
    const ClosestPoints cp = closest_points(a1, b1, Eigen::Vector2d(pop.r.row(t)) + shift,
                                            Eigen::Vector2d(pop.r.row(t + 1)) + shift);
    s = cp.s;
    u = cp.t;
    const bool poles = cp.s == (pop.ke[ch] > 0 ? 0.0 : 1.0) && cp.t == (pop.ke[ct] > 0 ? 1.0 : 0.0);
    const double d = std::sqrt(cp.dist2);
    if (!poles || !g.acts(d)) return Eigen::Vector2d::Zero();
    return (-g.magnitude(d) / d) * cp.d;
  };
  for (int c = 0; c < pop.cells(); ++c) {
    const int h = c * N + head_segment(pop, c), t = c * N + tail_segment(pop, c);
    for (int o = 0; o < pop.cells(); ++o) {  // c's head, ascending tail segment ids (o's tail)
      if (o == c && spc == 1) continue;
      double s, u;
      const Eigen::Vector2d f = pair_force(c, o, s, u);
      if (f.isZero(0)) continue;
      F.row(h) += ((1 - s) * f).transpose();
      F.row(h + 1) += (s * f).transpose();
    }
    for (int o = 0; o < pop.cells(); ++o) {  // c's tail, ascending head segment ids
      if (o == c && spc == 1) continue;
      double s, u;
      const Eigen::Vector2d f = pair_force(o, c, s, u);
      if (f.isZero(0)) continue;
      F.row(t) -= ((1 - u) * f).transpose();
      F.row(t + 1) -= (u * f).transpose();
    }
  }
  return F;
}

}  // namespace

TEST_CASE("HeadTailGuiding's own broad phase over the end segments: the forces of a brute force over all heads and tails") {
  ModelParams m;
  m.law_values["guiding.head_tail_adhesion"] = 1;
  m.law_values["guiding.max_force"] = 200e-12;
  m.law_values["guiding.distance"] = 0.25e-6;
  const int N = m.cell.N;
  const double l0 = m.cell.l0(), span = (N - 1) * l0, gap = 0.52e-6;
  SUBCASE("columns head to tail, ids not in the order of the bins") {
    // Columns of straight cells head to tail, 0.52 um apart, rows W apart: every head has three
    // tails within W + d_g (ahead at 0.52 um and both diagonals at 0.72 um), in different bins.
    m.domain.periodic = false;
    const GuidingGeometry g = GuidingGeometry::from(m);
    Rng rng(21);
    const int cols = 6, rows = 8;
    Population pop = init::random(m.cell, cols * rows, 100e-6, false, rng, false);
    for (int a = 0; a < cols; ++a)
      for (int b = 0; b < rows; ++b) {
        const int c = (b * 7 + a * 3) % (cols * rows);
        pop.ke[c] = 1;  // head: particle 0, at the +x end
        for (int i = 0; i < N; ++i) {
          pop.r(c * N + i, 0) = a * (span + gap) + span - i * l0 + 1e-9 * b;
          pop.r(c * N + i, 1) = b * m.cell.W;
        }
      }
    HeadTailGuiding term(GuidingCase::Adhesion, g);
    BodyAxes ax;
    compute_body_axes(pop, pop.r, 0, pop.cells(), ax, m.rules);
    const ForceContext ctx{pop, pop.r, ax, nullptr};
    Positions alone = Positions::Zero(pop.r.rows(), 2), prepared = alone;
    term.add(ctx, 0, pop.cells(), alone);  // without prepare(): a grid of its own for the call
    term.prepare(ctx);
    for (int first = 0; first < pop.cells(); first += 5) term.add(ctx, first, std::min(pop.cells(), first + 5), prepared);
    const Positions ref = adhesion_brute_force(pop, g);
    CHECK(ref.cwiseAbs().maxCoeff() > 1e-12);
    CHECK((alone - ref).cwiseAbs().maxCoeff() == 0);
    CHECK((prepared - ref).cwiseAbs().maxCoeff() == 0);
  }
  SUBCASE("a jittered periodic crowd in both directions, one end segment stretched across it") {
    m.domain.periodic = true;
    m.domain.side = std::sqrt(300 / 5e10);
    const GuidingGeometry g = GuidingGeometry::from(m);
    Rng rng(8);
    Population pop = init::random(m.cell, 300, m.domain.side, false, rng);
    for (int p = 0; p < pop.particles(); ++p) pop.r(p, 0) += rng.uniform(-0.5, 0.5) * m.cell.W;
    pop.r(N - 1, 1) += 20e-6;
    HeadTailGuiding term(GuidingCase::Adhesion, g);
    BodyAxes ax;
    compute_body_axes(pop, pop.r, 0, pop.cells(), ax, m.rules);
    const ForceContext ctx{pop, pop.r, ax, nullptr};
    term.prepare(ctx);
    Positions F = Positions::Zero(pop.r.rows(), 2);
    term.add(ctx, 0, pop.cells(), F);
    const Positions ref = adhesion_brute_force(pop, g);
    CHECK(ref.cwiseAbs().maxCoeff() > 1e-12);
    CHECK((F - ref).cwiseAbs().maxCoeff() == 0);
  }
}

TEST_CASE("Model: guiding does not widen the shared broad phase, which stays at the contacts' reach") {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = std::sqrt(300 / 5e10);
  Rng rng(8);
  const Population pop = init::random(m.cell, 300, m.domain.side, false, rng);
  Model plain(m);
  m.law_values["guiding.active_following"] = 1;
  Model guided(m);
  Positions F;
  plain.forces(pop, pop.r, F);
  guided.forces(pop, pop.r, F);
  CHECK(guided.neighbour_list().grid().bin_size() == plain.neighbour_list().grid().bin_size());
}

TEST_CASE("Model::velocity: 1 and 2 threads bit-identical; the prepared list equals a term used alone") {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = std::sqrt(300 / 5e10);
  Rng rng(3);
  Population pop = init::random(m.cell, 300, m.domain.side, false, rng);
  for (int p = 0; p < pop.particles(); ++p) pop.r(p, 0) += rng.uniform(-0.5, 0.5) * m.cell.W;
  Model model(m);
  Positions v1, v2, F;
  omp_set_num_threads(1);
  model.velocity(pop, pop.r, v1);
  omp_set_num_threads(2);
  model.velocity(pop, pop.r, v2);
  CHECK((v1 - v2).cwiseAbs().maxCoeff() == 0);
  CHECK(v1.cwiseAbs().maxCoeff() > 0);
  // SegmentContact alone (no prepare: its own list) against the Model's forces minus the rest.
  model.forces(pop, pop.r, F);
  ModelParams no = m;
  no.contacts = false;
  Model without(no);
  Positions Fn;
  without.forces(pop, pop.r, Fn);
  const Positions alone = contacts(pop, m.domain.side, m.cell.W, SegmentContact(m.cell.k_c, m.cell.W, m.domain.side));
  CHECK(alone.cwiseAbs().maxCoeff() > 1e-12);
  CHECK((F - Fn - alone).cwiseAbs().maxCoeff() <= 1e-9 * F.cwiseAbs().maxCoeff());
}

TEST_CASE("Model::last_forces: the last velocity()'s forces at exactly that state, else nothing") {
  ModelParams m;
  m.domain.periodic = true;
  m.domain.side = std::sqrt(60 / 5e10);
  Rng rng(5);
  Population pop = init::random(m.cell, 60, m.domain.side, false, rng);
  Model model(m);
  Positions v, F, G;
  model.velocity(pop, pop.r, v);
  CHECK_FALSE(model.last_forces(pop, pop.r, F));  // not remembering yet
  model.remember_evaluations();
  model.velocity(pop, pop.r, v);
  REQUIRE(model.last_forces(pop, pop.r, F));
  model.forces(pop, pop.r, G);
  CHECK((F - G).cwiseAbs().maxCoeff() == 0);
  CHECK_FALSE(model.last_forces(pop, pop.r, F));  // forces() overwrote the state
  model.velocity(pop, pop.r, v);
  Positions r = pop.r;
  r(7, 1) = std::nextafter(r(7, 1), 1.0);
  CHECK_FALSE(model.last_forces(pop, r, F));  // one bit of one position differs
  pop.ke[3] = -pop.ke[3];
  CHECK_FALSE(model.last_forces(pop, pop.r, F));  // an engine direction differs
}
