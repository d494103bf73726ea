#pragma once
// Narrow phase geometry: closest points of two line segments
// (Ericson, Real-Time Collision Detection, 5.1.9; thesis reference [33]).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace myxo {

struct ClosestPoints {
  double s;             // parameter on segment 1 (P_1 in the thesis), in [0,1]
  double t;             // parameter on segment 2 (P_2), in [0,1]
  Eigen::Vector2d d;    // Q1(s) - Q2(t)
  double dist2;         // |d|^2
};

// Segment 1 is p1 + s (q1 - p1), segment 2 is p2 + t (q2 - p2).
inline ClosestPoints closest_points(const Eigen::Vector2d& p1, const Eigen::Vector2d& q1,
                                    const Eigen::Vector2d& p2, const Eigen::Vector2d& q2) {
  const Eigen::Vector2d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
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
  ClosestPoints out;
  out.s = s;
  out.t = t;
  out.d = (p1 + s * d1) - (p2 + t * d2);
  out.dist2 = out.d.squaredNorm();
  return out;
}

// Minimum-image shift to add to a point near b so that it is nearest to a,
// in a periodic square box of side `box` (box <= 0: open plane, no shift).
inline Eigen::Vector2d periodic_shift(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double box) {
  if (box <= 0) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d delta = a - b;
  return Eigen::Vector2d(std::nearbyint(delta.x() / box) * box, std::nearbyint(delta.y() / box) * box);
}

}  // namespace myxo
