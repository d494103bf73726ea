#pragma once
// 3D views: cells as shaded tubes (capsules of radius R centred at z = R),
// ray-cast per fragment against the cell's N-1 segments on a screen-space
// quad, with analytic antialiasing of the silhouette and gl_FragDepth for
// occlusion; plus the substrate plane with a 10 um grid.
#include <Eigen/Dense>

#include "camera.hpp"
#include "cell_buffers.hpp"

namespace myxo::render::detail {

struct TubeParams {
  const Camera* camera = nullptr;
  float viewport[4] = {0, 0, 1, 1};  // x, y, w, h in GL window pixels
  int N = 0;
  float radius = 0.25f;
  float clip[4] = {0, 0, 0, 0};      // world clip rect (empty = none)
};

class TubePass {
 public:
  void create();
  void destroy();
  void draw(const CellBuffers& cells, const TubeParams& p) const;
  // Substrate: rectangle [x0,x1]x[y0,y1] at z = 0; the box (if non-empty) lighter.
  void draw_floor(const TubeParams& p, const Bounds& floor, const float box[4]) const;

 private:
  GLuint prog_ = 0, floor_prog_ = 0, floor_vao_ = 0;
};

}  // namespace myxo::render::detail
