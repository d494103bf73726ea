#pragma once
// Narrow phase geometry: closest points of two line segments
// (Ericson, Real-Time Collision Detection, 5.1.9; thesis reference [33]).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace myxo {

// atan2(y, x) for the bends of a chain, its hot path (docs/NUMERICS.md "Bend angles"). For
// x > 0 and |y| <= x / 5 (bends below 11.3 degrees: every joint of the scenes measured) the
// Taylor series of atan(z), z = y / x, to z^21: its truncation is below 2e-17 of z, and it is
// summed as z - z u p(u) so that its rounding is essentially that of z (within 2 ulp of
// std::atan2, tested). Elsewhere, std::atan2. A quarter of glibc's instructions.
inline double bend_atan2(double y, double x) {
  if (x > 0 && std::abs(y) <= 0.2 * x) {
    const double z = y / x, u = z * z;
    double p = -1.0 / 21;  // p(u) = 1/3 - u/5 + u^2/7 - ... - u^9/21
    p = p * u + 1.0 / 19;
    p = p * u - 1.0 / 17;
    p = p * u + 1.0 / 15;
    p = p * u - 1.0 / 13;
    p = p * u + 1.0 / 11;
    p = p * u - 1.0 / 9;
    p = p * u + 1.0 / 7;
    p = p * u - 1.0 / 5;
    p = p * u + 1.0 / 3;
    return z - z * u * p;
  }
  return std::atan2(y, x);
}

// Signed angle from l1 to l2 in (-pi, pi]: atan2 of cross and dot, accurate also near 0 and pi.
// The bend alpha_i of an angular spring (thesis 2.2, docs/MODEL.md D3).
inline double signed_angle(const Eigen::Vector2d& l1, const Eigen::Vector2d& l2) {
  return bend_atan2(l1.x() * l2.y() - l1.y() * l2.x(), l1.dot(l2));
}

// The unsigned angle between l1 and l2 in [0, pi] (3D: the bend alpha_i of thesis 6.2, D27).
inline double unsigned_angle(const Eigen::Vector3d& l1, const Eigen::Vector3d& l2) {
  return bend_atan2(l1.cross(l2).norm(), l1.dot(l2));
}

template <int D>
struct ClosestPointsD {
  double s;                        // parameter on segment 1 (P_1 in the thesis), in [0,1]
  double t;                        // parameter on segment 2 (P_2), in [0,1]
  Eigen::Matrix<double, D, 1> d;   // Q1(s) - Q2(t)
  double dist2;                    // |d|^2
};
using ClosestPoints = ClosestPointsD<2>;

// Segment 1 is p1 + s (q1 - p1), segment 2 is p2 + t (q2 - p2). D = 2 or 3.
template <int D>
inline ClosestPointsD<D> closest_points(const Eigen::Matrix<double, D, 1>& p1, const Eigen::Matrix<double, D, 1>& q1,
                                        const Eigen::Matrix<double, D, 1>& p2, const Eigen::Matrix<double, D, 1>& q2) {
  using V = Eigen::Matrix<double, D, 1>;
  const V d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-30;
  double s = 0, t = 0;
  if (a <= eps && e <= eps) {
    s = t = 0;
  } else if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  ClosestPointsD<D> out;
  out.s = s;
  out.t = t;
  out.d = (p1 + s * d1) - (p2 + t * d2);
  out.dist2 = out.d.squaredNorm();
  return out;
}

// Where the "interval" contact rule applies a contact (docs/MODEL.md D20): parameters s on
// segment 1 and t on segment 2, and d = Q1(s) - Q2(t), the line the force acts along.
template <int D>
struct ContactPointsD {
  double s, t;
  Eigen::Matrix<double, D, 1> d;
};
using ContactPoints = ContactPointsD<2>;

// Segments whose lines are at least this far from parallel get the closest-point rule unchanged.
constexpr double kParallelBlendAngle = 10.0 * 3.14159265358979323846 / 180.0;  // rad
constexpr double kSinParallelBlendAngle = 0.17364817766693034;                 // sin(10 degrees)

// The interval rule. For parallel segments the closest points are not unique: every pair over the
// overlap of the two segments (along their common direction) is equally close, and the thesis's
// closest pair jumps from one end of that overlap to the other as a segment turns through
// parallel. Here the contact sits at the middle of the overlap interval, measured along the
// bisector of the two directions (so both segments agree on it), and is blended into the closest
// points with the weight w = smoothstep(sin(theta) / sin(kParallelBlendAngle)) of the angle
// theta between the lines: w = 0 at parallel, w = 1 (exactly the closest points, cp) from
// kParallelBlendAngle on. Segments that do not overlap along the bisector get the ends that face
// each other (the closest pair of parallel segments), so the rule is continuous there too.
// Symmetric: swapping the segments swaps s and t and negates d.
// In 3D, sin(theta) is |d1 x d2| / (|d1| |d2|).
template <int D>
inline ContactPointsD<D> interval_contact(const Eigen::Matrix<double, D, 1>& p1, const Eigen::Matrix<double, D, 1>& q1,
                                          const Eigen::Matrix<double, D, 1>& p2, const Eigen::Matrix<double, D, 1>& q2,
                                          const ClosestPointsD<D>& cp) {
  using V = Eigen::Matrix<double, D, 1>;
  const V d1 = q1 - p1, d2 = q2 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), b = d1.dot(d2);
  double cross;
  if constexpr (D == 2)
    cross = d1.x() * d2.y() - d1.y() * d2.x();
  else
    cross = d1.cross(d2).norm();
  const double len = std::sqrt(a * e);
  constexpr double sin_blend = kSinParallelBlendAngle;
  // Far from parallel (or a degenerate segment): the closest points, bit for bit.
  if (!(len > 0) || std::abs(cross) >= sin_blend * len) return {cp.s, cp.t, cp.d};
  const double x = std::abs(cross) / (sin_blend * len);
  const double w = x * x * (3 - 2 * x);
  // Bisector of the two directions (segment 2 turned to point the same way), unnormalised.
  const double la = std::sqrt(a), le = std::sqrt(e);
  const V axis = d1 / la + (b >= 0 ? 1.0 : -1.0) * d2 / le;
  const double xa1 = axis.dot(p1), xb1 = axis.dot(q1), xa2 = axis.dot(p2), xb2 = axis.dot(q2);
  // Middle of the overlap [max of the starts, min of the ends]; in the gap if they do not overlap.
  const double mid = 0.5 * (std::max(xa1, std::min(xa2, xb2)) + std::min(xb1, std::max(xa2, xb2)));
  const double s_mid = std::clamp((mid - xa1) / (xb1 - xa1), 0.0, 1.0);
  const double t_mid = std::clamp((mid - xa2) / (xb2 - xa2), 0.0, 1.0);
  ContactPointsD<D> out;
  out.s = s_mid + w * (cp.s - s_mid);
  out.t = t_mid + w * (cp.t - t_mid);
  out.d = (p1 + out.s * d1) - (p2 + out.t * d2);
  return out;
}

// Whether the bounding boxes of segments [a1, b1] and [a2, b2] are more than `gap` apart along
// some axis: then no point of one is within gap of the other (the cheap pre-test, no division).
template <int D>
inline bool boxes_farther_than(const Eigen::Matrix<double, D, 1>& a1, const Eigen::Matrix<double, D, 1>& b1,
                               const Eigen::Matrix<double, D, 1>& a2, const Eigen::Matrix<double, D, 1>& b2,
                               double gap) {
  for (int k = 0; k < D; ++k)
    if (std::max(a1[k], b1[k]) + gap < std::min(a2[k], b2[k]) || std::max(a2[k], b2[k]) + gap < std::min(a1[k], b1[k]))
      return true;
  return false;
}

// Minimum-image shift to add to a point near b so that it is nearest to a,
// in a periodic square box of side `box` (box <= 0: open plane, no shift). x and y only: in 3D
// the z component is 0 (the substrate is periodic, the height above it is not).
template <int D>
inline Eigen::Matrix<double, D, 1> periodic_shift(const Eigen::Matrix<double, D, 1>& a,
                                                  const Eigen::Matrix<double, D, 1>& b, double box) {
  using V = Eigen::Matrix<double, D, 1>;
  if (box <= 0) return V::Zero();
  const V delta = a - b;
  V out = V::Zero();
  // Within half a box the rounded quotient is 0: skip the division (the same value, bit for bit).
  const double half = 0.5 * box;
  if (!(std::abs(delta.x()) < half)) out.x() = std::nearbyint(delta.x() / box) * box;
  if (!(std::abs(delta.y()) < half)) out.y() = std::nearbyint(delta.y() / box) * box;
  return out;
}

// 2D overloads for callers holding rows or expressions (the templates above deduce nothing from
// them): the D = 2 templates.
inline ClosestPoints closest_points(const Eigen::Vector2d& p1, const Eigen::Vector2d& q1, const Eigen::Vector2d& p2,
                                    const Eigen::Vector2d& q2) {
  return closest_points<2>(p1, q1, p2, q2);
}
inline ContactPoints interval_contact(const Eigen::Vector2d& p1, const Eigen::Vector2d& q1, const Eigen::Vector2d& p2,
                                      const Eigen::Vector2d& q2, const ClosestPoints& cp) {
  return interval_contact<2>(p1, q1, p2, q2, cp);
}
inline Eigen::Vector2d periodic_shift(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double box) {
  return periodic_shift<2>(a, b, box);
}

}  // namespace myxo
