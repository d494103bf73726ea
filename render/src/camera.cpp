#include "camera.hpp"

#include <algorithm>
#include <cmath>

namespace myxo::render::detail {
namespace {
using M4 = Eigen::Matrix4f;
using V3 = Eigen::Vector3f;

M4 ortho(float l, float r, float b, float t, float n, float f) {
  M4 m = M4::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

M4 look_at(const V3& eye, const V3& target, const V3& up) {
  V3 f = (target - eye).normalized();
  V3 s = f.cross(up).normalized();
  V3 u = s.cross(f);
  M4 m = M4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

M4 perspective(float fovy, float aspect, float n, float f) {
  float t = 1.0f / std::tan(fovy / 2);
  M4 m;
  m.setZero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m;
}

void finish(Camera& c) { c.inv_view_proj = c.view_proj.inverse(); }
}  // namespace

Camera make_top(const Bounds& b, int vp_w, int vp_h) {
  Camera c;
  double aspect = static_cast<double>(vp_w) / vp_h;
  double hw = 0.5 * b.w(), hh = 0.5 * b.h();
  if (hw / hh < aspect) hw = hh * aspect; else hh = hw / aspect;
  c.visible = {b.cx() - hw, b.cx() + hw, b.cy() - hh, b.cy() + hh};
  M4 proj = ortho(static_cast<float>(c.visible.x0), static_cast<float>(c.visible.x1),
                  static_cast<float>(c.visible.y0), static_cast<float>(c.visible.y1), -100, 100);
  c.view = look_at(V3(0, 0, 50), V3(0, 0, 0), V3(0, 1, 0));
  c.view_proj = proj * c.view;
  c.proj_y = proj(1, 1);
  c.um_per_px = 2 * hw / vp_w;
  c.eye = V3(static_cast<float>(b.cx()), static_cast<float>(b.cy()), 50);
  finish(c);
  return c;
}

Camera make_perspective(const Bounds& b, double height_um, int vp_w, int vp_h, double elevation) {
  Camera c;
  c.ortho = false;
  const float fovy = 30.0f * static_cast<float>(M_PI) / 180.0f, elev = static_cast<float>(elevation);
  const float aspect = static_cast<float>(vp_w) / static_cast<float>(vp_h);
  const V3 target(static_cast<float>(b.cx()), static_cast<float>(b.cy()), 0);
  const V3 dir(0, -std::cos(elev), std::sin(elev));
  const float diag = static_cast<float>(std::hypot(b.w(), b.h()));
  auto build = [&](float dist) -> M4 {
    V3 eye = target + dist * dir;
    float n = std::max(0.01f, dist - diag), f = dist + diag + 10;
    M4 proj = perspective(fovy, aspect, n, f), view = look_at(eye, target, V3(0, 0, 1));
    M4 vp = proj * view;
    return vp;
  };
  auto fits = [&](float dist) {
    M4 vp = build(dist);
    for (int i = 0; i < 8; ++i) {
      Eigen::Vector4f p((i & 1) ? static_cast<float>(b.x1) : static_cast<float>(b.x0),
                        (i & 2) ? static_cast<float>(b.y1) : static_cast<float>(b.y0),
                        (i & 4) ? static_cast<float>(height_um) : 0.0f, 1.0f);
      Eigen::Vector4f q = vp * p;
      if (q.w() <= 0) return false;
      if (std::abs(q.x() / q.w()) > 0.97f || std::abs(q.y() / q.w()) > 0.97f) return false;
    }
    return true;
  };
  float lo = 0.1f * diag, hi = 20.0f * diag + 10;
  for (int it = 0; it < 40; ++it) {
    float mid = 0.5f * (lo + hi);
    if (fits(mid)) hi = mid; else lo = mid;
  }
  c.view_proj = build(hi);
  c.eye = target + hi * dir;
  c.view = look_at(c.eye, target, V3(0, 0, 1));
  c.proj_y = 1.0f / std::tan(fovy / 2);
  finish(c);
  return c;
}

Camera make_front(const Bounds& b, double height_um, int vp_w, int vp_h) {
  Camera c;
  double aspect = static_cast<double>(vp_w) / vp_h;
  double hw = 0.5 * b.w() * 1.02, hh = hw / aspect;
  if (hh < 2 * height_um) { hh = 2 * height_um; hw = hh * aspect; }
  const double z_lo = -0.6 * hh;  // substrate (z = 0) at 30% of the height
  // Eye at y below the domain, looking +y; camera x = world x, camera y = world z.
  const float ey = static_cast<float>(b.y0 - 50);
  M4 proj = ortho(static_cast<float>(b.cx() - hw), static_cast<float>(b.cx() + hw), static_cast<float>(z_lo),
                  static_cast<float>(z_lo + 2 * hh), 0.0f, static_cast<float>(b.h() + 200));
  c.view = look_at(V3(0, ey, 0), V3(0, ey + 1, 0), V3(0, 0, 1));
  c.view_proj = proj * c.view;
  c.proj_y = proj(1, 1);
  c.um_per_px = 2 * hw / vp_w;
  c.eye = V3(static_cast<float>(b.cx()), ey, 0);
  finish(c);
  return c;
}

}  // namespace myxo::render::detail
