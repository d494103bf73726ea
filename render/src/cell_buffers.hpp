#pragma once
// GPU-side copy of one frame's cells: particle positions (um) and per-segment
// colours in texture buffers, plus one instance per drawn cell image.
#include <cstdint>
#include <vector>

#include "gl_util.hpp"

namespace myxo::render::detail {

struct Instance {       // one drawn copy of a cell (the cell or a periodic image)
  float bbox[4];        // x0, y0, x1, y1 of the cell's particles, um (unshifted)
  float shift[2];       // periodic image offset, um
  int32_t cell;         // index into the position buffer (cell * N)
  int32_t lead;         // 1: particle 0 leads, 0: particle N-1 leads
};

class CellBuffers {
 public:
  void create();
  void destroy();
  // positions: cells*N*2 floats (um); colours: cells*(N-1) RGBA8.
  void upload(const std::vector<float>& positions, const std::vector<uint8_t>& colours,
              const std::vector<Instance>& instances);
  void bind() const;  // VAO + textures: unit 0 positions, unit 1 colours
  int instances() const { return count_; }

 private:
  TextureBuffer pos_, col_;
  GLuint vao_ = 0, vbo_ = 0;
  size_t vbo_capacity_ = 0;
  int count_ = 0;
};

}  // namespace myxo::render::detail
