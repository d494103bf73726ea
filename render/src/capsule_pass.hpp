#pragma once
// Flat capsules on a plane z = const: one instanced quad per cell image; the
// fragment shader takes the distance to the cell's N-1 segments (capsule SDF)
// and turns it into antialiased coverage, a thin outline and a darker leading
// pole. Also draws soft drop shadows for the 3D views.
#include <Eigen/Dense>

#include "cell_buffers.hpp"

namespace myxo::render::detail {

struct FlatParams {
  Eigen::Matrix4f view_proj;
  int N = 0;
  float radius = 0.25f;       // um
  float z = 0;                // plane height, um
  float pad = 0.5f;           // quad padding around the bbox, um
  float clip[4] = {0, 0, 0, 0};  // world clip rect x0,y0,x1,y1 (empty = none)
  bool shadow = false;        // soft dark blob instead of a cell
  float shadow_offset[2] = {0, 0};
  float shadow_alpha = 0.3f;
};

class CapsulePass {
 public:
  void create();
  void destroy();
  void draw(const CellBuffers& cells, const FlatParams& p) const;

 private:
  GLuint prog_ = 0;
};

}  // namespace myxo::render::detail
