#pragma once
// GPU-side copy of one frame's cells, already projected to window pixels:
// per drawn instance 2N texels (axis points x, y, radius px; then the drop
// shadow points), per-segment colours, and one quad per instance.
#include <cstdint>
#include <vector>

#include "gl_util.hpp"

namespace myxo::render::detail {

struct Instance {       // one drawn copy of a cell (the cell or a periodic image), world um
  float bbox[4];        // x0, y0, x1, y1 of the cell's particles (unshifted)
  float shift[2];       // periodic image offset
  int32_t cell;         // cell index
  int32_t lead;         // 1: particle 0 leads, 0: particle N-1 leads
};

struct GpuInstance {    // what the capsule pass draws
  float bbox_px[4];     // window-pixel quad x0, y0, x1, y1 (GL, y up)
  int32_t index;        // instance index into the point buffer (2N texels each)
  int32_t cell;         // cell index into the colour buffer (N-1 texels each)
  int32_t lead;
  int32_t pad = 0;
};

class CellBuffers {
 public:
  void create();
  void destroy();
  // points: instances*2N*4 floats; colours: cells*(N-1)*4 bytes.
  void upload(const std::vector<float>& points, const std::vector<uint8_t>& colours,
              const std::vector<GpuInstance>& instances);
  void bind() const;  // VAO + textures: unit 0 points, unit 1 colours
  int instances() const { return count_; }

 private:
  TextureBuffer pts_, col_;
  GLuint vao_ = 0, vbo_ = 0;
  size_t vbo_capacity_ = 0;
  int count_ = 0;
};

}  // namespace myxo::render::detail
