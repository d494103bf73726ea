#pragma once
// One frame's cells, projected to window pixels (capsule_geometry), and their
// GPU-side copy for the top view's tile shader: per drawn instance 2N texels
// (axis points x, y, radius px; then the drop shadow points) and per-segment
// colours, as texture buffers.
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

struct Chunk {          // consecutive segments of one instance, and the oriented quad fitted around them
  float corner_px[2];   // window-pixel quad corner (GL, y up)
  float edges_px[4];    // the quad's two edge vectors: corner + a e1 + b e2, a, b in [0, 1]
  int32_t index;        // instance index into the point buffer (2N texels each)
  int32_t cell;         // cell index into the colour buffer (N-1 texels each)
  int32_t lead;
  int32_t segments;     // first | last << 8 | stride << 16: the chunk's segments (inclusive), and
                        // for a whole cell drawn coarsely the particle stride of its polyline
};

class CellBuffers {
 public:
  void create();
  void destroy();
  // points: instances*2N*4 floats; colours: cells*(N-1)*4 bytes.
  void upload(const std::vector<float>& points, const std::vector<uint8_t>& colours);
  // An empty VAO (a core profile draws only with one bound; the tile pass's quad comes from
  // gl_VertexID) + textures: unit 0 points, unit 1 colours.
  void bind() const;

 private:
  TextureBuffer pts_, col_;
  GLuint vao_ = 0;
};

}  // namespace myxo::render::detail
