#pragma once
// Force laws of thesis 2.2, one class per law, one file per class.
// A ForceTerm adds its forces (N) to F for particle positions r (m). Terms
// are evaluated cell by cell: a term writes only the rows of the cells it is
// asked for, so cells can be spread over threads without racing and the sum
// is the same bit for bit whatever the thread count.
#include <memory>
#include <string>
#include <vector>

#include "myxo/energy.hpp"
#include "myxo/params.hpp"
#include "myxo/population.hpp"

namespace myxo {

class NeighbourGrid;

// Per-particle unit tangent (direction of motion, thesis 2.2 "Engine forces")
// and unit normal (tangent rotated by pi/2), shared by engine and drag.
struct Frames {
  Positions t, n;
};

// What a force term may read while it adds forces.
struct ForceContext {
  const Population& pop;     // topology, engine directions
  const Positions& r;        // positions being evaluated (an integrator stage)
  const Frames& frames;      // tangents and normals at r
  const NeighbourGrid* grid; // broad phase, built at r (nullptr if no contacts)
};

class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  virtual std::string name() const = 0;
  // Adds the forces on the particles of cells [first, last) to F.
  virtual void add(const ForceContext& ctx, int first, int last, Positions& F) const = 0;
  // An engine term (F^e of the power balance) rather than a conservative one (F^c = -grad E).
  virtual bool engine() const { return false; }
};

// Hooke's law along each spring l_i = r_{i+1} - r_i. The force on particle i
// is +k^l (l_i - l0) l_i/l_i (the thesis prints a minus sign: a typo, see docs/MODEL.md).
class LinearSpring final : public ForceTerm {
 public:
  LinearSpring(double k_l, double l0) : k_(k_l), l0_(l0) {}
  std::string name() const override { return "LinearSpring"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  // Its potential energy over cells [first, last) (myxo/energy.hpp).
  double energy(const Population& pop, const Positions& r, int first, int last) const {
    return linear_spring_energy(pop, r, k_, l0_, first, last);
  }
 private:
  double k_, l0_;
};

// Torques k^a alpha_i about r_{i+1} on particles i and i+2 (thesis 2.2).
class AngularSpring final : public ForceTerm {
 public:
  // l_min: shortest lever arm (docs/MODEL.md D24); 0 = the thesis's 1 / |l| at any length.
  explicit AngularSpring(double k_a, double l_min = 0) : k_(k_a), l_min2_(l_min * l_min) {}
  std::string name() const override { return "AngularSpring"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  double energy(const Population& pop, const Positions& r, int first, int last) const {
    return angular_spring_energy(pop, r, k_, first, last);
  }
 private:
  double k_, l_min2_;
};

// F^e/N along the tangent on every particle.
class DistributedEngine final : public ForceTerm {
 public:
  explicit DistributedEngine(double F_e) : F_(F_e) {}
  std::string name() const override { return "DistributedEngine"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  bool engine() const override { return true; }
 private:
  double F_;
};

// F^e along the tangent on the trailing particle.
class RearEngine final : public ForceTerm {
 public:
  explicit RearEngine(double F_e) : F_(F_e) {}
  std::string name() const override { return "RearEngine"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  bool engine() const override { return true; }
 private:
  double F_;
};

// Segment-segment collisions between non-adjacent segments (thesis 2.2),
// split (1-P), P over the segment ends. Needs ctx.grid.
class SegmentContact final : public ForceTerm {
 public:
  // chapter3: the improved rules of thesis 3.2 (Fig 3.3): no doubled force at a shared
  // endpoint and no end-to-end contact next to a lateral one.
  // parallel: where the force acts on nearly parallel segments (docs/MODEL.md D20): the thesis's
  // closest points, or the middle of their overlap blended into them (`interval_contact`).
  // gap: segments i, j of one cell with |i - j| < gap are never in contact (same_cell_gap).
  SegmentContact(double k_c, double W, double box, bool chapter3 = false,
                 ParallelContacts parallel = ParallelContacts::Thesis, int gap = 2)
      : k_(k_c), W_(W), box_(box), chapter3_(chapter3), interval_(parallel == ParallelContacts::Interval),
        gap_(gap) {}
  std::string name() const override { return "SegmentContact"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  // Strain energy per segment of cells [first, last) (thesis 5.2): each contact's
  // (1/2) k^c (W - d)^2 split half to each of its two segments. out has cells*(N-1) entries.
  void segment_energy(const ForceContext& ctx, int first, int last, std::vector<double>& out) const;
 private:
  // Calls fn(own segment id, own segment start row, whether it is segment 1 of the canonical
  // pair, closest points, a1, b1, a2, b2) for every contact of cell c's segments.
  template <class Fn>
  void for_each_contact(const ForceContext& ctx, int c, Fn&& fn) const;
  // The force loop, compiled once per rule so that the default path carries no test of the rule.
  template <bool kInterval>
  void add_forces(const ForceContext& ctx, int first, int last, Positions& F) const;
  bool chapter3_keeps(const ForceContext& ctx, int p1, int i1, int p2, int i2, const Eigen::Vector2d& shift,
                      double s, double t) const;
  double k_, W_, box_;
  bool chapter3_, interval_;
  int gap_;
};

// The smallest index distance at which two segments of one straight cell at rest are W or more
// apart: |i - j| - 1 rest lengths l0 lie between them (docs/MODEL.md D23). 2 (adjacent segments
// only) for l0 >= W, the thesis's cells; 5 for N = 30.
int same_cell_gap(double W, double l0);
// BendingLimiter's reach: min(W, l0), and exactly W when l0 = W within rounding (D23).
double limiter_reach(double W, double l0);

// Chapter 2 limiter: pushes r_i and r_{i+2} apart when closer than `reach`: W in the thesis
// (l0 = W), min(W, l0) in general, which keeps its bend threshold of 120 degrees (D23).
class BendingLimiter final : public ForceTerm {
 public:
  BendingLimiter(double k_c, double reach) : k_(k_c), reach_(reach) {}
  std::string name() const override { return "BendingLimiter"; }
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  double energy(const Population& pop, const Positions& r, int first, int last) const {
    return bending_limiter_energy(pop, r, k_, reach_, first, last);
  }
 private:
  double k_, reach_;
};

// Tangents and normals. Chapter 2: t_i along -k^e (l_{i-1} + l_i). Chapter 3 (Fig 3.2):
// towards the particle in front, -k^e l_{i-1} or -k^e l_i (docs/MODEL.md D15). Ends (both):
// -k^e l_1 and -k^e l_{N-1}.
void compute_frames(const Population& pop, const Positions& r, int first, int last, Frames& out,
                    Rules rules = Rules::Chapter2);

// Anisotropic overdamped drag (thesis 2.2): v = (t.F/zeta^t) t + (n.F/zeta^n) n.
// With lateral restriction (thesis 3.2, `LateralRestriction`) a restricted particle has
// zeta^n = drag_ratio * zeta^t.
class AnisotropicDrag {
 public:
  AnisotropicDrag(double zeta_t, double zeta_n, double restricted_ratio = 1.0)
      : inv_t_(1.0 / zeta_t), inv_n_(1.0 / zeta_n), inv_restricted_(1.0 / (restricted_ratio * zeta_t)) {}
  // restricted: per-particle flags, or nullptr / empty for none.
  void velocity(const Frames& fr, const Positions& F, int row_first, int row_last, Positions& v,
                const std::vector<uint8_t>* restricted = nullptr) const;
 private:
  double inv_t_, inv_n_, inv_restricted_;
};

}  // namespace myxo
