#pragma once
// Cameras for the three views. World units on the GPU are micrometres;
// z is up from the substrate (z = 0). Image +y is world +y in the top view.
#include <Eigen/Dense>
#include <cmath>

namespace myxo::render::detail {

struct Bounds {  // world rectangle, um
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

struct Camera {
  Eigen::Matrix4f view_proj = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f inv_view_proj = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();  // world -> eye
  float proj_y = 1;  // projection (1,1): pixel radius = R * proj_y * vp_h / 2 / w
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();  // perspective eye, um
  bool ortho = true;
  double um_per_px = 0;  // > 0 when a scale bar is meaningful (orthographic)
  Bounds visible;        // top view: world rectangle that fills the viewport
};

// Top view: bounds expanded to the viewport aspect, centred.
Camera make_top(const Bounds& b, int vp_w, int vp_h);
// Oblique perspective from the -y side at `elevation` (rad) above the substrate, fitting b.
Camera make_perspective(const Bounds& b, double height_um, int vp_w, int vp_h, double elevation = 35 * M_PI / 180);
// Orthographic side view looking along +y; substrate at 30% image height.
Camera make_front(const Bounds& b, double height_um, int vp_w, int vp_h);

}  // namespace myxo::render::detail
