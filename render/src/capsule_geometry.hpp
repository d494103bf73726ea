#pragma once
// Cells in window-pixel space: the CPU projects each cell's particles (axis at
// height W/2) and its drop-shadow points to pixels, and cuts every drawn copy
// into chunks of consecutive segments, each with an oriented quad fitted around
// it (project_cells, used by every view). The top view bins the chunks into
// tiles for its shader (tile_pass); the perspective and front views composite
// them on the CPU (capsule_raster). Instances come sorted far-to-near in the
// 3D views (painter's order), so no depth buffer is needed.
#include <Eigen/Dense>
#include <vector>

#include "camera.hpp"
#include "cell_buffers.hpp"

namespace myxo::render::detail {

struct CapsuleParams {
  const Camera* camera = nullptr;
  float viewport[4] = {0, 0, 1, 1};  // GL window x, y, w, h
  int N = 0;
  float radius = 0.25f;              // um
  bool shaded = false;               // tube lighting (3D views)
  bool shadows = false;              // drop shadows (perspective)
  float shadow_alpha = 0.28f;
  float clip[4] = {0, 0, 0, 0};      // world clip rect (empty = none)
  int clip_mode = 0;                 // 0 none, 1 plane z (top/perspective), 2 x only (front)
  const std::vector<float>* heights = nullptr;  // 3D frames: axis height per particle (um); else W/2
};

// Light direction (world, towards the light) and the shadow offset it implies.
Eigen::Vector3f light_direction();

// Project instances to window pixels: points (2N texels of x, y, r_px, 1/|segment|^2 px^-2 per
// instance) and quads. Instances with a particle behind the camera are dropped.
void project_cells(const std::vector<float>& positions_um, const std::vector<Instance>& instances,
                   const CapsuleParams& p, std::vector<float>& points, std::vector<Chunk>& out);

}  // namespace myxo::render::detail
