#pragma once
// GLSL shared by the passes that shade cells from the distance d (px) of a pixel to a cell's
// axis, br the cell's radius (px): coverage, darker leading pole, thin outline. Inserted into
// their fragment shaders after the declarations.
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

}  // namespace myxo::render::detail
