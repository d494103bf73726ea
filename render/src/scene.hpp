#pragma once
// Frame -> GPU-ready scene: validation, positions in um, per-segment colours,
// periodic images as instances, world bounds and the colour scale.
#include <cstdint>
#include <vector>

#include "camera.hpp"
#include "cell_buffers.hpp"
#include "colour_maps.hpp"
#include "myxo/render.hpp"

namespace myxo::render::detail {

struct SceneData {
  std::vector<float> positions;   // cells*N*2 (x, y), um, for 2D and 3D frames
  std::vector<float> heights;     // 3D frames: cells*N axis heights z, um; empty in 2D (axis at W/2)
  std::vector<uint8_t> colours;   // cells*(N-1)*4, RGBA8
  std::vector<Instance> instances;
  Bounds bounds;                  // periodic: the box; open: fitted/fixed extent
  Bounds view;                    // what the camera fits: bounds, or the RenderOptions camera square
  Scale scale;                    // colour bar scale (speed, strain)
  double radius_um = 0.25;
};

// Throws std::invalid_argument for malformed frames or missing fields.
void build_scene(const Frame& f, const RenderOptions& opt, SceneData& out);
// Reorder instances far-to-near for the 3D views (front: by y, else by eye distance).
void sort_back_to_front(SceneData& s, const Camera& cam, bool by_y);

}  // namespace myxo::render::detail
