// Short-range guiding (thesis 5.2): head-to-tail adhesion (a), active following (b), passive
// following (c), and the form of the guiding range (docs/MODEL.md D28, D29).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "myxo/laws/head_tail_adhesion.hpp"
#include "myxo/model.hpp"
#include "myxo/neighbour_grid.hpp"
#include "myxo/scenario.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::follower_and_leader;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The same, with the leader moved sideways so that its tail particle lies at distance W + gap from
// the follower's head in the direction `angle` (rad) from the x axis: the pull has a normal part.
Population beside(const CellParams& c, double gap, double angle) {
  Population p = follower_and_leader(c, gap);
  const double d = c.W + gap;
  const Eigen::RowVector2d tail = p.r.row(2 * c.N - 1);
  const Eigen::RowVector2d shift = Eigen::RowVector2d(d * std::cos(angle), d * std::sin(angle)) - tail;
  for (int i = 0; i < c.N; ++i) p.r.row(c.N + i) += shift;
  return p;
}

ModelParams guided(double F_max_pN = 200, double d_g_um = 0.25, const char* which = "guiding.head_tail_adhesion") {
  ModelParams m;
  m.domain.periodic = false;
  m.contacts = m.bending_limiter = false;  // the guiding force alone
  m.reversal.enabled = false;
  m.law_values[which] = 1;
  m.law_values["guiding.max_force"] = F_max_pN * 1e-12;
  m.law_values["guiding.distance"] = d_g_um * 1e-6;
  return m;
}

Positions forces(const ModelParams& m, const Population& p) {
  Model model(m);
  Positions F;
  model.forces(p, p.r, F);
  return F;
}

Positions velocity(const ModelParams& m, const Population& p) {
  Model model(m);
  Positions v;
  model.velocity(p, p.r, v);
  return v;
}

ModelParams unguided(ModelParams m) {
  for (const char* k : {"guiding.head_tail_adhesion", "guiding.active_following", "guiding.passive_following"})
    m.law_values[k] = 0;
  return m;
}

const char* const kCases[] = {"guiding.head_tail_adhesion", "guiding.active_following", "guiding.passive_following"};

}  // namespace

TEST_CASE("HeadTailAdhesion: k^g (d - W) between head and tail for W < d < W + d_g, F^g_max at the edge (D28)") {
  const ModelParams m = guided();
  const CellParams& c = m.cell;
  const int N = c.N;
  const double d_g = 0.25e-6, F_max = 200e-12;
  CHECK(Model(m).term_names() == std::vector<std::string>{"LinearSpring", "AngularSpring", "DistributedEngine",
                                                          "HeadTailAdhesion"});
  for (double frac : {0.2, 0.5, 1 - 1e-9}) {
    CAPTURE(frac);
    const Population p = follower_and_leader(c, frac * d_g);
    // The engines alone (no adhesion) for comparison.
    ModelParams off = m;
    off.law_values["guiding.head_tail_adhesion"] = 0;
    const Positions F = forces(m, p) - forces(off, p);
    // Follower's head (row 0) pulled forward (+x), leader's tail (row 2N-1) back, equal and opposite.
    CHECK(F(0, 0) == doctest::Approx(F_max * frac).epsilon(1e-9));
    CHECK(F(2 * N - 1, 0) == doctest::Approx(-F_max * frac).epsilon(1e-9));
    CHECK(F.col(0).sum() == doctest::Approx(0).scale(1e-12 * F_max));
    CHECK(F.col(1).cwiseAbs().maxCoeff() == 0);
    CHECK(F.rowwise().norm().maxCoeff() == doctest::Approx(F_max * frac).epsilon(1e-9));  // only the poles
  }
  // Beyond the edge, and in contact (d <= W): nothing.
  ModelParams off = m;
  off.law_values["guiding.head_tail_adhesion"] = 0;
  for (double gap : {d_g * (1 + 1e-6), 2 * d_g, -0.1e-6}) {
    CAPTURE(gap);
    const Population p = follower_and_leader(c, gap);
    CHECK((forces(m, p) - forces(off, p)).cwiseAbs().maxCoeff() == 0);
  }
  // A head facing a head is not a head-to-tail pair.
  Population p = follower_and_leader(c, 0.5 * d_g);
  p.ke[1] = -1;  // the leader now heads -x: its particle N-1 is its head
  CHECK((forces(m, p) - forces(off, p)).cwiseAbs().maxCoeff() == 0);
}

TEST_CASE("HeadTailAdhesion: 100 pN engine plus 200 pN guiding moves the follower at 3 v_b (thesis 5.2)") {
  const ModelParams m = guided();
  const Population p = follower_and_leader(m.cell, 0.25e-6 * (1 - 1e-12));
  Model model(m);
  Positions v;
  model.velocity(p, p.r, v);
  const int N = m.cell.N;
  const double vb = m.cell.v_b;
  // A straight cell along x: mean v_x = sum F_x / (N zeta^t); springs sum to zero.
  CHECK(v.topRows(N).col(0).mean() == doctest::Approx(3 * vb).epsilon(1e-6));     // follower: (100 + 200) / 100
  CHECK(v.bottomRows(N).col(0).mean() == doctest::Approx(-vb).epsilon(1e-6));     // leader: (100 - 200) / 100
}

TEST_CASE("HeadTailAdhesion: scenario keys, units and the leave-out rule") {
  const Scenario none = parse_scenario("", "x.toml");
  const auto names = Model(none.model).term_names();
  CHECK(std::find(names.begin(), names.end(), "HeadTailAdhesion") == names.end());  // off by default
  const Scenario s = parse_scenario("[guiding]\nhead_tail_adhesion = true\nmax_force = 100\ndistance = 0.3\n", "x.toml");
  CHECK(s.model.law_values.at("guiding.max_force") == 100 * 1e-12);
  CHECK(s.model.law_values.at("guiding.distance") == 0.3 * 1e-6);
  const auto on = Model(s.model).term_names();
  CHECK(std::find(on.begin(), on.end(), "HeadTailAdhesion") != on.end());
  CHECK_THROWS_WITH_AS(parse_scenario("[guiding]\nmax_force = -1\n", "x.toml"),
                       "x.toml: guiding.max_force: -1 is out of range; allowed: > 0 pN", ScenarioError);
}

TEST_CASE("HeadTailAdhesion in 3D: the same pair lifted to z = W/2 gives the same forces, none along z") {
  const ModelParams m = guided();
  const Population p2 = follower_and_leader(m.cell, 0.1e-6);
  Population p3;
  p3.resize(2, m.cell.N, 3);
  p3.r.leftCols(2) = p2.r;
  p3.r.col(2).setConstant(0.25e-6);
  const Positions F2 = forces(m, p2), F3 = forces(m, p3);
  CHECK((F3.leftCols(2) - F2).cwiseAbs().maxCoeff() <= 1e-9 * F2.cwiseAbs().maxCoeff());
  CHECK(F3.col(2).cwiseAbs().maxCoeff() == 0);
  CHECK(F3(0, 0) > 0);  // the follower's head pulled forward in 3D too
}

TEST_CASE("ActiveFollowing (case b): a follower held at d_g glides at (F^e + F^g_max)/F^e v_b = 3 v_b, the leader at v_b") {
  const ModelParams m = guided(200, 0.25, "guiding.active_following");
  CHECK(Model(m).term_names().back() == "ActiveFollowing");
  const int N = m.cell.N;
  const double vb = m.cell.v_b, F_e = m.cell.F_e, F_max = 200e-12;
  const Population p = follower_and_leader(m.cell, 0.25e-6 * (1 - 1e-12));
  const Positions v = velocity(m, p), v0 = velocity(unguided(m), p);
  CHECK(v.topRows(N).col(0).mean() == doctest::Approx((F_e + F_max) / F_e * vb).epsilon(1e-6));  // 3 v_b
  CHECK(v.topRows(N).col(0).mean() == doctest::Approx(3 * vb).epsilon(1e-6));
  CHECK((v.bottomRows(N) - v0.bottomRows(N)).cwiseAbs().maxCoeff() == 0);  // the leader: untouched
  CHECK(v.bottomRows(N).col(0).mean() == doctest::Approx(vb).epsilon(1e-12));
  // Only the follower's head particle feels it (pole to pole: P_1 = 0).
  const Positions F = forces(m, p) - forces(unguided(m), p);
  CHECK(F(0, 0) == doctest::Approx(F_max).epsilon(1e-9));
  CHECK(F.rowwise().norm().sum() == doctest::Approx(F_max).epsilon(1e-9));
  // 100 pN of guiding: (100 + 100)/100 v_b (Movie 5.5).
  const ModelParams weak = guided(100, 0.25, "guiding.active_following");
  CHECK(velocity(weak, p).topRows(N).col(0).mean() == doctest::Approx(2 * vb).epsilon(1e-6));
}

TEST_CASE("HeadTailAdhesion (case a): the pair's forces sum to zero and the leader slows") {
  const ModelParams m = guided();
  const int N = m.cell.N;
  for (double frac : {0.3, 0.9}) {
    CAPTURE(frac);
    const Population p = follower_and_leader(m.cell, frac * 0.25e-6);
    const Positions F = forces(m, p) - forces(unguided(m), p);
    CHECK(F.col(0).sum() == doctest::Approx(0).scale(1e-12 * 200e-12));
    CHECK(F.col(1).sum() == doctest::Approx(0).scale(1e-12 * 200e-12));
    const Positions v = velocity(m, p);
    CHECK(v.bottomRows(N).col(0).mean() == doctest::Approx((1 - 2 * frac) * m.cell.v_b).epsilon(1e-6));
    CHECK(v.bottomRows(N).col(0).mean() < m.cell.v_b);
    CHECK(v.topRows(N).col(0).mean() == doctest::Approx((1 + 2 * frac) * m.cell.v_b).epsilon(1e-6));
  }
}

TEST_CASE("PassiveFollowing (case c): the follower's speed along its axis never changes, only its head turns") {
  const ModelParams m = guided(200, 0.25, "guiding.passive_following");
  const ModelParams off = unguided(m);
  const CellParams& c = m.cell;
  const int N = c.N;
  int steered = 0;
  // The leader's tail beside and ahead of the follower's head, the follower straight or bent.
  for (double dy : {0.0, 0.2e-6, -0.35e-6})
    for (double bend : {0.0, 0.05}) {
      CAPTURE(dy);
      CAPTURE(bend);
      Population p = follower_and_leader(c, 0.1e-6);
      for (int i = 0; i < N; ++i) {
        const double a = bend * i;
        p.r(i, 1) = -c.l0() * i * std::sin(a) * 0.5;  // a gentle curve
        p.r(N + i, 1) += dy;
      }
      const Positions v = velocity(m, p), v0 = velocity(off, p);
      Model model(m);
      Positions F;
      model.forces(p, p.r, F);
      const BodyAxes& ax = model.axes();
      for (int i = 0; i < N; ++i) {  // t.v = t.F / zeta^t: the tangential speed of every particle
        CAPTURE(i);
        CHECK(ax.t.row(i).dot(v.row(i)) == doctest::Approx(ax.t.row(i).dot(v0.row(i))).epsilon(1e-12).scale(1e-12 * c.v_b));
      }
      CHECK((v.bottomRows(N) - v0.bottomRows(N)).cwiseAbs().maxCoeff() == 0);  // the leader: untouched
      if ((v.topRows(N) - v0.topRows(N)).cwiseAbs().maxCoeff() > 1e-3 * c.v_b) ++steered;
    }
  CHECK(steered >= 4);  // the lateral offsets and the bent follower do get steered
}

TEST_CASE("Guiding: no force at d <= W or d >= W + d_g, for all three cases") {
  const double d_g = 0.25e-6;
  for (const char* which : kCases) {
    CAPTURE(which);
    const ModelParams m = guided(200, 0.25, which);
    for (double gap : {-0.1e-6, 0.0, d_g, d_g * (1 + 1e-9), 2 * d_g}) {
      CAPTURE(gap);
      const Population p = beside(m.cell, gap, 0.5);  // 0.5 rad off the axis: a normal part too
      CHECK((forces(m, p) - forces(unguided(m), p)).cwiseAbs().maxCoeff() == 0);
    }
    // Just inside either bound it acts (for case c: F^g sin(0.5 rad) across the axis).
    for (double gap : {1e-3 * d_g, d_g * (1 - 1e-9)}) {
      CAPTURE(gap);
      const Population p = beside(m.cell, gap, 0.5);
      const double F = (forces(m, p) - forces(unguided(m), p)).row(0).norm();
      const double full = 200e-12 * gap / d_g;
      CHECK(F == doctest::Approx(which == kCases[2] ? full * std::sin(0.5) : full).epsilon(1e-6));
    }
  }
}

TEST_CASE("guiding.form = axis: d_g is the axis distance, the force at its edge F^g_max (d_g - W)/d_g (D28)") {
  ModelParams m = guided(200, 2.5, "guiding.active_following");  // the thesis's printed 2.5 um
  m.law_values["guiding.form"] = 1;
  const double W = m.cell.W, d_g = 2.5e-6;
  const Population edge = follower_and_leader(m.cell, (d_g - W) * (1 - 1e-12));
  CHECK(forces(m, edge)(0, 0) - forces(unguided(m), edge)(0, 0) ==
        doctest::Approx(200e-12 * (d_g - W) / d_g).epsilon(1e-9));  // 160 pN
  const Population out = follower_and_leader(m.cell, d_g - W);
  CHECK((forces(m, out) - forces(unguided(m), out)).cwiseAbs().maxCoeff() == 0);
  // Read from a scenario; an axis d_g inside the cell is refused, and so are two cases at once.
  const Scenario s = parse_scenario("[guiding]\nactive_following = true\nform = \"axis\"\ndistance = 2.5\n", "x.toml");
  CHECK(s.model.law_values.at("guiding.form") == 1);
  CHECK(Model(s.model).term_names().back() == "ActiveFollowing");
  CHECK_THROWS_WITH_AS(parse_scenario("[guiding]\nform = \"axis\"\n", "x.toml"),
                       "x.toml: guiding.distance: with guiding.form = \"axis\" it must exceed cell.width; allowed: > 0 um",
                       ScenarioError);
  CHECK_THROWS_WITH_AS(parse_scenario("[guiding]\nactive_following = true\nhead_tail_adhesion = true\n", "x.toml"),
                       doctest::Contains("at most one of guiding.head_tail_adhesion"), ScenarioError);
}

TEST_CASE("guiding.taper: the edge value falls linearly to zero beyond W + d_g; 0 is the thesis's step (D76)") {
  const double d_g = 0.25e-6, F_max = 200e-12, taper = 0.05e-6;
  for (const char* which : kCases) {
    CAPTURE(which);
    ModelParams m = guided(200, 0.25, which);
    ModelParams tapered = m;
    tapered.law_values["guiding.taper"] = taper;
    const ModelParams off = unguided(m);
    // The pull on the follower's head (row 0, +x) at a gap: thesis law, tapered law.
    auto pull = [&](const ModelParams& mm, double gap) {
      const Population p = follower_and_leader(m.cell, gap);
      return (forces(mm, p) - forces(off, p))(0, 0);
    };
    // Inside the thesis range the two laws are the same, bit for bit, at the edge too.
    for (double gap : {0.1 * d_g, 0.7 * d_g, d_g * (1 - 1e-9)}) CHECK(pull(tapered, gap) == pull(m, gap));
    // Beyond it: the thesis's force is zero at once, the tapered one F^g_max (1 - x / taper).
    for (double x : {1e-6, 0.25, 0.5, 0.9}) {
      CAPTURE(x);
      const double gap = d_g + x * taper;
      CHECK(pull(m, gap) == 0);
      if (std::string(which) == "guiding.passive_following") {
        CHECK(pull(tapered, gap) == 0);  // straight head-on pair: all of it is along the body
      } else {
        CHECK(pull(tapered, gap) == doctest::Approx(F_max * (1 - x)).epsilon(1e-6));
      }
    }
    for (double gap : {d_g + taper * (1 + 1e-6), d_g + 2 * taper}) CHECK(pull(tapered, gap) == 0);
    // The term's reach (the broad phase's bin) grows by the taper, and so does the engagement of D30.
    const GuidingGeometry g = GuidingGeometry::from(m), gt = GuidingGeometry::from(tapered);
    CHECK(HeadTailGuiding(GuidingCase::Active, gt).reach() == doctest::Approx(m.cell.W + d_g + taper).epsilon(1e-12));
    CHECK(HeadTailGuiding(GuidingCase::Active, g).reach() == doctest::Approx(m.cell.W + d_g).epsilon(1e-12));
    Population p = follower_and_leader(m.cell, d_g + 0.5 * taper);
    std::vector<char> held;
    HeadEngagement(g).engaged(p, held);
    CHECK(held[0] == 0);
    HeadEngagement(gt).engaged(p, held);
    CHECK(held[0] == 1);
    CHECK(held[1] == 0);
    // An oblique pair (the leader's tail 60 degrees off the follower's axis): the whole force on
    // the head, steering part included, scales by (1 - x / taper) beyond the edge.
    auto head_force = [&](double gap) {
      const Population q = beside(m.cell, gap, kPi / 3);
      const Positions F = forces(tapered, q) - forces(off, q);
      return Eigen::Vector2d(F.row(0).transpose() + F.row(1).transpose());
    };
    const Eigen::Vector2d edge = head_force(d_g * (1 - 1e-12));
    CHECK(std::abs(edge.y()) > 0.5 * F_max);  // a normal (steering) part, in all three cases
    for (double x : {0.25, 0.5}) {
      CAPTURE(x);
      const Eigen::Vector2d f = head_force(d_g + x * taper);
      CHECK(f.x() == doctest::Approx((1 - x) * edge.x()).epsilon(1e-6));
      CHECK(f.y() == doctest::Approx((1 - x) * edge.y()).epsilon(1e-6));
    }
  }
}

TEST_CASE("guiding.taper: a scenario key in um, 0 .. 0.25, default 0") {
  const Scenario s = parse_scenario("[guiding]\nactive_following = true\ntaper = 0.05\n", "x.toml");
  CHECK(s.model.law_values.at("guiding.taper") == doctest::Approx(0.05e-6).epsilon(1e-12));
  CHECK(GuidingGeometry::from(parse_scenario("", "x.toml").model).taper == 0);
  CHECK_THROWS_WITH(parse_scenario("[guiding]\nactive_following = true\ntaper = 0.3\n", "x.toml"),
                    doctest::Contains("x.toml: guiding.taper"));
}

namespace {
// Cell A (head pole, particle 0, at the origin, body along -x, heading +x) and cell B antiparallel
// beside it, heading -x: both k^e = +1, B's particle 0 at its -x end, so B's tail pole (particle
// N-1) is at (tail_x, W + gap), next to A's head segment: side by side, not end to end. B is tilted
// by 0.02 rad away from A about its tail pole, so no two segments are exactly parallel and every
// closest point is unique.
Population antiparallel(const CellParams& c, double gap, double tail_x) {
  Population p;
  p.resize(2, c.N);
  const double l0 = c.l0(), tilt = 0.02;
  for (int i = 0; i < c.N; ++i) {
    const double back = (c.N - 1 - i) * l0;  // distance from B's tail pole along its body
    p.r.row(i) = Eigen::RowVector2d(-i * l0, 0);
    p.r.row(c.N + i) = Eigen::RowVector2d(tail_x - back * std::cos(tilt), c.W + gap + back * std::sin(tilt));
  }
  return p;
}

// The same cells with each one's particles numbered from the other end and k^e = -1: the same
// bodies, heads and tails, so the guiding forces must be the same, row for row reversed.
Population mirrored(const Population& p) {
  Population q = p;
  for (int c = 0; c < p.cells(); ++c) {
    for (int i = 0; i < p.N; ++i) q.r.row(c * p.N + i) = p.r.row(c * p.N + p.N - 1 - i);
    q.ke[static_cast<size_t>(c)] = -p.ke[static_cast<size_t>(c)];
  }
  return q;
}

Positions guiding_forces(const ModelParams& m, const Population& p) { return forces(m, p) - forces(unguided(m), p); }

Positions mirrored_back(const Positions& F, int N) {
  Positions G = F;
  for (Eigen::Index c = 0; c < F.rows() / N; ++c)
    for (int i = 0; i < N; ++i) G.row(c * N + i) = F.row(c * N + N - 1 - i);
  return G;
}

// The guiding forces of p and of mirrored(p), rows mapped back, agree to rounding.
void check_mirror(const ModelParams& m, const Population& p) {
  const Positions F = guiding_forces(m, p), G = mirrored_back(guiding_forces(m, mirrored(p)), p.N);
  CHECK((F - G).cwiseAbs().maxCoeff() <= 1e-9 * 200e-12);
}
}  // namespace

TEST_CASE("guiding.pair: poles (P_1 = 0 on the head, P_2 = 1 on the tail: end to end) and head_pole (D78)") {
  for (const char* which : kCases) {
    const std::string name = which;
    CAPTURE(name);
    ModelParams seg = guided(200, 0.25, which), pol = seg;
    seg.law_values["guiding.pair"] = 0;
    pol.law_values["guiding.pair"] = 1;
    CHECK(GuidingGeometry::from(guided(200, 0.25, which)).pairs == PairRule::Poles);  // the default
    // End to end, straight or at 0.5 rad: the closest points are the poles, so both readings agree
    // bit for bit (and the force is there; straight, case c has nothing across the body to give).
    for (double angle : {0.0, 0.5}) {
      CAPTURE(angle);
      const Population p = beside(seg.cell, 0.1e-6, angle);
      const Positions F = guiding_forces(pol, p);
      if (angle > 0 || which != kCases[2]) CHECK(F.cwiseAbs().maxCoeff() > 10e-12);
      CHECK((forces(pol, p) - forces(seg, p)).cwiseAbs().maxCoeff() == 0);
    }
    // Side by side: B's tail pole 0.1 um beside A's head segment, level with its middle. The
    // segment reading attracts them (k^g gap = 80 pN across); the pole reading does not.
    const Population side = antiparallel(seg.cell, 0.1e-6, -0.5 * seg.cell.l0());
    const double across = guiding_forces(seg, side).cwiseAbs().maxCoeff();
    CHECK(across > 10e-12);
    CHECK(guiding_forces(pol, side).cwiseAbs().maxCoeff() == 0);
    // The head pole beside the tail segment's middle (B's tail pole 0.3 um ahead): the same.
    const Population ahead = antiparallel(seg.cell, 0.1e-6, 0.3e-6);
    CHECK(guiding_forces(seg, ahead).cwiseAbs().maxCoeff() > 10e-12);
    CHECK(guiding_forces(pol, ahead).cwiseAbs().maxCoeff() == 0);
    // head_pole: the head pole to any point of the tail segment. It keeps "ahead" (A's head pole
    // beside B's tail segment) exactly as the segment reading, and drops "side" (the tail pole
    // beside the middle of the head segment).
    ModelParams hp = seg;
    hp.law_values["guiding.pair"] = 2;
    CHECK(guiding_forces(hp, ahead).row(0).norm() > 10e-12);
    CHECK((guiding_forces(hp, ahead).row(0) - guiding_forces(seg, ahead).row(0)).cwiseAbs().maxCoeff() == 0);
    CHECK(guiding_forces(hp, side).cwiseAbs().maxCoeff() == 0);
    const Population end = beside(seg.cell, 0.1e-6, 0.5);
    CHECK((forces(hp, end) - forces(seg, end)).cwiseAbs().maxCoeff() == 0);
    // k^e = -1: the head pole is the head segment's P = 1 end and the tail pole the tail
    // segment's P = 0 end. The mirrored cells give the same forces under every reading, for
    // both the head's and the tail's side of the pair (case a).
    for (const ModelParams* r : {&seg, &pol, &hp})
      for (const Population* q : {&end, &side, &ahead}) check_mirror(*r, *q);
    CHECK(guiding_forces(pol, mirrored(end)).cwiseAbs().maxCoeff() > 10e-12);
    CHECK(guiding_forces(pol, mirrored(side)).cwiseAbs().maxCoeff() == 0);
    CHECK(guiding_forces(pol, mirrored(ahead)).cwiseAbs().maxCoeff() == 0);
    CHECK(guiding_forces(hp, mirrored(ahead)).cwiseAbs().maxCoeff() > 10e-12);
  }
}

TEST_CASE("guiding.pair = poles: reversal suppression counts end-to-end heads only (D78, D30)") {
  ModelParams m = guided(200, 0.25, "guiding.active_following");
  m.law_values["guiding.pair"] = 1;
  std::vector<char> held;
  HeadEngagement poles(GuidingGeometry::from(m));
  poles.engaged(follower_and_leader(m.cell, 0.1e-6), held);
  CHECK(held == std::vector<char>{1, 0});  // the follower's head, end to end; the leader's head is free
  const Population side = antiparallel(m.cell, 0.1e-6, -0.5 * m.cell.l0());
  poles.engaged(side, held);
  CHECK(held == std::vector<char>{0, 0});
  m.law_values["guiding.pair"] = 0;
  HeadEngagement segments(GuidingGeometry::from(m));
  segments.engaged(side, held);
  CHECK(held == std::vector<char>{1, 1});  // the segment reading: each head is beside the other's tail
}

TEST_CASE("guiding.pair: a scenario choice, poles (default), segments or head_pole") {
  CHECK(GuidingGeometry::from(parse_scenario("", "x.toml").model).pairs == PairRule::Poles);
  const Scenario g = parse_scenario("[guiding]\nhead_tail_adhesion = true\npair = \"segments\"\n", "x.toml");
  CHECK(g.model.law_values.at("guiding.pair") == 0);
  CHECK(GuidingGeometry::from(g.model).pairs == PairRule::Segments);
  const Scenario s = parse_scenario("[guiding]\nhead_tail_adhesion = true\npair = \"poles\"\n", "x.toml");
  CHECK(s.model.law_values.at("guiding.pair") == 1);
  CHECK(GuidingGeometry::from(s.model).pairs == PairRule::Poles);
  const Scenario h = parse_scenario("[guiding]\nhead_tail_adhesion = true\npair = \"head_pole\"\n", "x.toml");
  CHECK(GuidingGeometry::from(h.model).pairs == PairRule::HeadPole);
  CHECK_THROWS_WITH_AS(parse_scenario("[guiding]\npair = \"ends\"\n", "x.toml"), doctest::Contains("x.toml: guiding.pair"),
                       ScenarioError);
}
