#pragma once
// Substrate for the 3D views: the plane z = 0 with a 10 um grid; inside the
// periodic box lighter than outside. Its outer edge, the box's edge and the grid
// lines are antialiased in the shader (no multisampling needed).
#include "camera.hpp"
#include "gl_util.hpp"

namespace myxo::render::detail {

class FloorPass {
 public:
  void create();
  void destroy();
  // Draw rectangle `floor` at z = 0; `box` x0,y0,x1,y1 (empty = no box).
  void draw(const Camera& cam, const Bounds& floor, const float box[4]) const;

 private:
  GLuint prog_ = 0, vao_ = 0;
};

}  // namespace myxo::render::detail
