#pragma once
// The cells of the perspective and front views, composited on the CPU over the
// frame the GL passes drew (background, substrate). Per pixel it evaluates what
// the top view's tile shader does (capsule SDF of the projected polyline: analytic
// antialiased coverage, outline, darker leading pole) plus the 3D terms: tube
// shading from an impostor normal and, in perspective, the soft drop shadow.
//
// Why not in GL: llvmpipe shades every 4x4 block a primitive touches with all 16
// lanes, and a 10000-cell frame is 10000 thin oriented quads a few pixels wide, so
// most lanes shade nothing; a constant-colour shader on the same quads already
// costs 10 ms, the real one 45-55 ms (docs/RENDER.md). Here each chunk visits only
// the 4x4 tiles within its reach, and rows are split between threads.
//
// Chunks are composited in the order given (far to near: painter's order), each
// pixel by exactly one thread, so the image does not depend on the thread count.
#include <cstdint>
#include <vector>

#include "capsule_geometry.hpp"

namespace myxo::render::detail {

// points and chunks as made by project_cells (GL window pixels, y up); colours: cells*(N-1)
// RGBA bytes; rgba: width x height RGBA bytes, row 0 = top of the image. threads >= 1.
void composite_capsules(const std::vector<float>& points, const std::vector<Chunk>& chunks,
                        const std::vector<uint8_t>& colours, const CapsuleParams& p, uint8_t* rgba, int width,
                        int height, int threads);

}  // namespace myxo::render::detail
