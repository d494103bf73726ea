#pragma once
// How a cell is shaded from the distance d (px) of a pixel to its axis, br its radius (px):
// coverage, darker leading pole, thin outline. Twice, with the same formulas: GLSL
// for the top view's tile shader (inserted after its declarations), C++ for the CPU
// compositing of the 3D views (capsule_raster). Change both or neither.
#include <algorithm>
#include <cmath>

namespace myxo::render::detail {

inline constexpr const char* kCellShadingGlsl = R"(
// Antialiased coverage: reaches 0.5 px beyond the radius; sub-pixel cells fade by width.
float cell_coverage(float d, float br) {
  float re = max(br, 0.5);
  return clamp(re - d + 0.5, 0.0, 1.0) * (br / re);
}
// The leading pole (lead: x, y, radius px of its particle) is darker.
vec3 lead_darkened(vec3 c, vec2 p, vec3 lead) {
  return c * (1.0 - 0.3 * (1.0 - smoothstep(0.9 * lead.z, 1.8 * lead.z, length(p - lead.xy))));
}
// A one pixel outline on cells wider than 3 px.
vec3 outlined(vec3 c, float d, float br) {
  float band = clamp(d - (br - 1.0) + 0.5, 0.0, 1.0) * clamp((br - 1.5) * 0.5, 0.0, 1.0);
  return mix(c, c * 0.55, band);
}
)";

inline float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }
inline float smoothstep(float e0, float e1, float x) {
  const float t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3.0f - 2.0f * t);
}
inline float cell_coverage(float d, float br) {
  const float re = std::max(br, 0.5f);
  return clamp01(re - d + 0.5f) * (br / re);
}
// The factor lead_darkened() applies; dl: distance to the leading particle, lead_r its radius.
inline float lead_factor(float dl, float lead_r) {
  return 1.0f - 0.3f * (1.0f - smoothstep(0.9f * lead_r, 1.8f * lead_r, dl));
}
// The factor outlined() applies: mix(c, 0.55 c, band).
inline float outline_factor(float d, float br) {
  const float band = clamp01(d - (br - 1.0f) + 0.5f) * clamp01((br - 1.5f) * 0.5f);
  return 1.0f - 0.45f * band;
}

}  // namespace myxo::render::detail
