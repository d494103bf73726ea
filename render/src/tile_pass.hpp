#pragma once
// Cells for the 2D top view, drawn tile by tile: the CPU bins every projected
// segment (the same points and quads project_cells makes) into the screen
// tiles its padded bounding box touches; one quad over the plot then runs a
// fragment shader that takes, per pixel, the distance to the segments of its
// tile only, finds each cell's nearest segment, shades it (cell_shading.hpp:
// coverage, colour, darker leading pole, thin outline) and composites the
// cells in drawing order. llvmpipe shades in 4x4 blocks, so thousands of thin
// quads pay mostly for partly covered blocks; one quad over the plot has none
// (docs/RENDER.md "How it draws").
#include <cstdint>
#include <vector>

#include "cell_buffers.hpp"
#include "gl_util.hpp"

namespace myxo::render::detail {

struct TileBins {
  int tile = 4;                          // px (2 and 4 measured alike, 8 is 1.5x slower: docs/RENDER.md)
  int x0 = 0, y0 = 0;                    // window px of tile (0, 0)
  int nx = 0, ny = 0;                    // tiles over the viewport
  std::vector<int32_t> ranges;           // per tile: first entry, count
  std::vector<int32_t> entries;          // per entry: slot, first particle, stride | lead << 16, cell
};

// Bins the segments of `quads` (points: 2N texels per slot, window px) over
// the viewport (GL window x, y, w, h).
void bin_segments(const std::vector<float>& points, const std::vector<Chunk>& quads, int N,
                  const float viewport[4], TileBins& bins);

class TilePass {
 public:
  void create();
  void destroy();
  // Draws over the current GL viewport with the cells' point and colour buffers bound
  // (CellBuffers::bind) and the bins just made.
  void draw(const CellBuffers& cells, const TileBins& bins, int N);

 private:
  GLuint prog_ = 0, vao_ = 0;
  TextureBuffer ranges_, entries_;
};

}  // namespace myxo::render::detail
