#include "tile_pass.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cell_shading.hpp"

namespace myxo::render::detail {
namespace {
const char* kVertex = R"(#version 330 core
void main() {  // one quad over the viewport
  gl_Position = vec4(float(gl_VertexID & 1) * 2.0 - 1.0, float(gl_VertexID >> 1) * 2.0 - 1.0, 0.0, 1.0);
}
)";

// The per-cell shading is the 3D views' (capsule_raster) without tube lighting (cell_shading.hpp);
// the loop visits a tile's entries, which come grouped by cell image in
// drawing order, and composites each finished cell over the ones before.
const char* kFragmentHead = R"(#version 330 core
uniform samplerBuffer points;   // per slot 2N texels: x, y, radius px, 1 / |segment|^2
uniform samplerBuffer colours;
uniform isamplerBuffer ranges;  // per tile: first entry, count
uniform isamplerBuffer entries; // slot, first particle, stride | lead << 16, cell
uniform int N;
uniform int tile;
uniform int tiles_x;
uniform ivec2 origin;           // window px of tile (0, 0)
out vec4 frag;
)";

const char* kFragmentBody = R"(
vec4 shade(vec2 p, ivec4 e, int seg, float t, float best, float br) {
  float d = sqrt(best);
  if (d - br >= 0.5) return vec4(0.0);
  float cov = cell_coverage(d, br);
  int st = e.z & 0xffff;  // a coarse segment spans st fine ones: colour of the one at t
  vec3 c = texelFetch(colours, e.w * (N - 1) + seg + min(int(t * float(st)), st - 1)).rgb;
  vec3 lead = texelFetch(points, e.x * 2 * N + ((e.z >> 16) != 0 ? 0 : N - 1)).xyz;
  c = outlined(lead_darkened(c, p, lead), d, br);
  return vec4(c * cov, cov);
}

void main() {
  vec2 p = gl_FragCoord.xy;
  ivec2 t = (ivec2(p) - origin) / tile;
  ivec2 r = texelFetch(ranges, t.y * tiles_x + t.x).xy;
  vec4 acc = vec4(0.0);  // premultiplied
  ivec4 cur = ivec4(-1);
  float best = 1e30, br = 0.0, bt = 0.0;
  int seg = 0;
  for (int k = r.x; k < r.x + r.y; ++k) {
    ivec4 e = texelFetch(entries, k);
    if (e.x != cur.x) {
      if (cur.x >= 0) { vec4 s = shade(p, cur, seg, bt, best, br); acc = s + (1.0 - s.a) * acc; }
      cur = e;
      best = 1e30;
      br = texelFetch(points, e.x * 2 * N).z;
    }
    int base = e.x * 2 * N + e.y;
    vec4 a = texelFetch(points, base), b = texelFetch(points, base + (e.z & 0xffff));
    vec2 pa = p - a.xy, ba = b.xy - a.xy;
    float t = clamp(dot(pa, ba) * a.w, 0.0, 1.0);
    vec2 q = pa - ba * t;
    float d2 = dot(q, q);
    if (d2 < best) { best = d2; seg = e.y; bt = t; }
  }
  if (cur.x >= 0) { vec4 s = shade(p, cur, seg, bt, best, br); acc = s + (1.0 - s.a) * acc; }
  if (acc.a <= 0.0) discard;
  frag = acc;
}
)";

// Calls f(tile index) for each tile the padded box of segment a-b touches.
template <class F>
void for_tiles(const float* a, const float* b, float pad, const TileBins& bins, F&& f) {
  const float inv = 1.0f / static_cast<float>(bins.tile), ox = static_cast<float>(bins.x0), oy = static_cast<float>(bins.y0);
  const int x0 = std::max(0, static_cast<int>(std::floor((std::min(a[0], b[0]) - pad - ox) * inv)));
  const int x1 = std::min(bins.nx - 1, static_cast<int>(std::floor((std::max(a[0], b[0]) + pad - ox) * inv)));
  const int y0 = std::max(0, static_cast<int>(std::floor((std::min(a[1], b[1]) - pad - oy) * inv)));
  const int y1 = std::min(bins.ny - 1, static_cast<int>(std::floor((std::max(a[1], b[1]) + pad - oy) * inv)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) f(y * bins.nx + x);
}
}  // namespace

void bin_segments(const std::vector<float>& points, const std::vector<Chunk>& quads, int N,
                  const float viewport[4], TileBins& bins) {
  // Tiles are aligned to window pixels (multiples of `tile`), so that at 4 px each
  // of llvmpipe's 4x4 shading blocks lies in one tile and runs one loop count.
  const int T = bins.tile;
  bins.x0 = static_cast<int>(std::floor(viewport[0] / static_cast<float>(T))) * T;
  bins.y0 = static_cast<int>(std::floor(viewport[1] / static_cast<float>(T))) * T;
  bins.nx = std::max(1, static_cast<int>(std::ceil((viewport[0] + viewport[2] - static_cast<float>(bins.x0)) / static_cast<float>(T))));
  bins.ny = std::max(1, static_cast<int>(std::ceil((viewport[1] + viewport[3] - static_cast<float>(bins.y0)) / static_cast<float>(T))));
  const size_t tiles = static_cast<size_t>(bins.nx) * static_cast<size_t>(bins.ny);
  bins.ranges.assign(2 * tiles, 0);
  // Each chunk's segments [s0, s1] at its stride; coverage reaches 0.5 px beyond
  // the radius (at least 0.5 px), as in project_cells' quads.
  auto each_segment = [&](auto&& g) {
    for (const Chunk& q : quads) {
      const int s0 = q.segments & 255, s1 = (q.segments >> 8) & 255, st = std::max(q.segments >> 16, 1);
      const float* base = &points[static_cast<size_t>(q.index) * 2 * static_cast<size_t>(N) * 4];
      for (int s = s0; s + st <= s1 + 1; s += st) {
        const float *a = base + 4 * s, *b = base + 4 * (s + st);
        const float pad = std::max(std::max(a[2], b[2]), 0.5f) + 0.75f;
        g(q, s, st, a, b, pad);
      }
    }
  };
  each_segment([&](const Chunk&, int, int, const float* a, const float* b, float pad) {
    for_tiles(a, b, pad, bins, [&](int t) { ++bins.ranges[2 * static_cast<size_t>(t) + 1]; });
  });
  int32_t total = 0;
  for (size_t t = 0; t < tiles; ++t) {
    bins.ranges[2 * t] = total;
    total += bins.ranges[2 * t + 1];
    bins.ranges[2 * t + 1] = 0;
  }
  bins.entries.resize(4 * static_cast<size_t>(total));
  each_segment([&](const Chunk& q, int s, int st, const float* a, const float* b, float pad) {
    for_tiles(a, b, pad, bins, [&](int t) {
      int32_t* r = &bins.ranges[2 * static_cast<size_t>(t)];
      int32_t* e = &bins.entries[4 * static_cast<size_t>(r[0] + r[1]++)];
      e[0] = q.index;
      e[1] = s;
      e[2] = st | (q.lead != 0 ? 1 << 16 : 0);
      e[3] = q.cell;
    });
  });
}

void TilePass::create() {
  const std::string fragment = std::string(kFragmentHead) + kCellShadingGlsl + kFragmentBody;
  prog_ = compile_program("tiles", kVertex, fragment.c_str());
  glUseProgram(prog_);
  glUniform1i(glGetUniformLocation(prog_, "points"), 0);
  glUniform1i(glGetUniformLocation(prog_, "colours"), 1);
  glUniform1i(glGetUniformLocation(prog_, "ranges"), 2);
  glUniform1i(glGetUniformLocation(prog_, "entries"), 3);
  glGenVertexArrays(1, &vao_);
  ranges_.create(GL_RG32I);
  entries_.create(GL_RGBA32I);
}

void TilePass::destroy() {
  if (prog_) glDeleteProgram(prog_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  prog_ = vao_ = 0;
  ranges_.destroy();
  entries_.destroy();
}

void TilePass::draw(const CellBuffers& cells, const TileBins& bins, int N) {
  if (bins.entries.empty()) return;
  ranges_.upload(bins.ranges.data(), bins.ranges.size() * sizeof(int32_t));
  entries_.upload(bins.entries.data(), bins.entries.size() * sizeof(int32_t));
  glUseProgram(prog_);
  glUniform1i(glGetUniformLocation(prog_, "N"), N);
  glUniform1i(glGetUniformLocation(prog_, "tile"), bins.tile);
  glUniform1i(glGetUniformLocation(prog_, "tiles_x"), bins.nx);
  glUniform2i(glGetUniformLocation(prog_, "origin"), bins.x0, bins.y0);
  cells.bind();
  ranges_.bind(2);
  entries_.bind(3);
  glBindVertexArray(vao_);
  glBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glBindVertexArray(0);
}

}  // namespace myxo::render::detail
