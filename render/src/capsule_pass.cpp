#include "capsule_pass.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cell_shading.hpp"

namespace myxo::render::detail {
namespace {
const char* kVertex = R"(#version 330 core
layout(location = 0) in vec2 corner;
layout(location = 1) in vec4 edges;
layout(location = 2) in ivec4 id;
uniform vec4 viewport;
flat out ivec4 v_id;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  vec2 px = corner + c.x * edges.xy + c.y * edges.zw;
  v_id = id;
  gl_Position = vec4((px - viewport.xy) / viewport.zw * 2.0 - 1.0, 0.0, 1.0);
}
)";

const char* kFragmentHead = R"(#version 330 core
uniform samplerBuffer points;
uniform samplerBuffer colours;
uniform int N;
uniform int shaded;
uniform int shadows;
uniform float shadow_alpha;
uniform vec3 light;       // eye space
uniform mat4 invVP;
uniform vec4 viewport;
uniform vec4 clip_rect;
uniform int clip_mode;
uniform float axis_z;
flat in ivec4 v_id;
out vec4 frag;
)";

const char* kFragmentBody = R"(
vec2 world_on_plane(vec2 w, float z) {
  vec2 ndc = (w - viewport.xy) / viewport.zw * 2.0 - 1.0;
  vec4 a = invVP * vec4(ndc, -1.0, 1.0), b = invVP * vec4(ndc, 1.0, 1.0);
  vec3 p0 = a.xyz / a.w, p1 = b.xyz / b.w;
  if (clip_mode == 2) return p0.xy;
  return mix(p0.xy, p1.xy, (z - p0.z) / (p1.z - p0.z));
}
bool outside(vec2 w) {
  return w.x < clip_rect.x || w.x >= clip_rect.z || (clip_mode == 1 && (w.y < clip_rect.y || w.y >= clip_rect.w));
}

// A quad covers one chunk of consecutive segments [s0, s1]; the nearest
// segment is searched over the chunk and one neighbour on each side, and a
// pixel is drawn only by the chunk that owns its nearest segment, so chunks
// of one cell neither overlap nor leave seams.
void main() {
  vec2 p = gl_FragCoord.xy;
  int base = v_id.x * 2 * N;
  int s0 = v_id.w & 255, s1 = (v_id.w >> 8) & 255, st = max(v_id.w >> 16, 1);
  int lo = max(s0 - 1, 0), hi = min(s1 + 1, N - 2);  // st > 1 only for a whole cell: lo = 0, hi = N - 2
  // One radius per cell (its variation along a cell under perspective is a
  // few percent), so the loop compares squared distances.
  float br = texelFetch(points, base).z;
  vec4 a = texelFetch(points, base + lo);  // x, y, radius, 1 / |segment|^2
  float best = 1e30;
  int seg = lo;
  float bt = 0.0;
  vec2 bq = vec2(0.0);
  for (int i = lo + st; i <= hi + 1; i += st) {
    vec4 b = texelFetch(points, base + i);
    vec2 pa = p - a.xy, ba = b.xy - a.xy;
    float t = clamp(dot(pa, ba) * a.w, 0.0, 1.0);
    vec2 q = pa - ba * t;
    float d2 = dot(q, q);
    if (d2 < best) { best = d2; seg = i - st; bq = q; bt = t; }
    a = b;
  }
  bool owned = seg >= s0 && seg <= s1;
  seg += min(int(bt * float(st)), st - 1);  // a coarse segment spans st fine ones: the one at t
  float cov = 0.0, cov_here = 0.0;  // drawn by this chunk; of the cell at this pixel
  vec3 c = vec3(0.0);
  if (sqrt(best) - br < 0.5) {
    float d = length(bq);
    cov_here = cell_coverage(d, br);
    if (owned) {
      cov = cov_here;
      c = texelFetch(colours, v_id.y * (N - 1) + seg).rgb;
      vec3 lead = texelFetch(points, base + (v_id.z != 0 ? 0 : N - 1)).xyz;
      c = lead_darkened(c, p, lead);
      if (shaded != 0) {
        float rho = min(d / max(br, 1e-3), 1.0);
        vec3 n = vec3((d > 0.0 ? bq / d : vec2(0.0)) * rho, sqrt(max(1.0 - rho * rho, 0.0)));
        float diff = max(dot(n, light), 0.0);
        float spec = pow(max(dot(reflect(-light, n), vec3(0.0, 0.0, 1.0)), 0.0), 40.0);
        c = min(c * (0.42 + 0.62 * diff) + vec3(0.25 * spec), vec3(1.0));
      }
      c = outlined(c, d, br);
      if (clip_mode != 0 && outside(world_on_plane(p, axis_z))) cov = cov_here = 0.0;
    } else if (clip_mode != 0 && outside(world_on_plane(p, axis_z))) {
      cov_here = 0.0;
    }
  }
  float sh = 0.0;
  if (shadows != 0 && cov_here < 1.0) {
    vec4 sa = texelFetch(points, base + N + lo);
    float sd2 = 1e30, sr = texelFetch(points, base + N).z;
    int sseg = lo;
    for (int i = lo + st; i <= hi + 1; i += st) {
      vec4 b = texelFetch(points, base + N + i);
      vec2 pa = p - sa.xy, ba = b.xy - sa.xy;
      vec2 q = pa - ba * clamp(dot(pa, ba) * sa.w, 0.0, 1.0);
      float d2 = dot(q, q);
      if (d2 < sd2) { sd2 = d2; sseg = i - st; }
      sa = b;
    }
    if (sseg >= s0 && sseg <= s1) {
      float sb = sqrt(sd2) - sr;
      float soft = max(0.8 * sr, 1.0);
      sh = shadow_alpha * (1.0 - smoothstep(-0.5 * soft, soft, sb));
      if (sh > 0.0 && clip_mode != 0 && outside(world_on_plane(p, 0.0))) sh = 0.0;
    }
  }
  float alpha = cov + sh * (1.0 - cov_here);
  if (alpha <= 0.0) discard;
  frag = vec4(c * cov, alpha);  // premultiplied; shadow is black
}
)";
}  // namespace

Eigen::Vector3f light_direction() { return Eigen::Vector3f(-0.40f, -0.35f, 0.85f).normalized(); }

namespace {
// Adds the oriented quads of one projected instance: chunks of `per_chunk`
// segments, each quad aligned with its chunk's end-to-end direction and padded
// by `pad` px around the chunk's body (and shadow) points.
void add_chunks(const float* pts, int N, bool shadows, int per_chunk, float pad, const GpuInstance& proto,
                std::vector<GpuInstance>& out) {
  for (int s0 = 0; s0 < N - 1; s0 += per_chunk) {
    const int s1 = std::min(s0 + per_chunk, N - 1) - 1;
    float ux = pts[4 * (s1 + 1)] - pts[4 * s0], uy = pts[4 * (s1 + 1) + 1] - pts[4 * s0 + 1];
    const float len = std::sqrt(ux * ux + uy * uy);
    if (len > 1e-3f) { ux /= len; uy /= len; } else { ux = 1; uy = 0; }
    float a0 = 1e30f, a1 = -1e30f, b0 = 1e30f, b1 = -1e30f;
    for (int pass = 0; pass < (shadows ? 2 : 1); ++pass)
      for (int k = s0; k <= s1 + 1; ++k) {
        const float* q = pts + 4 * (pass * N + k);
        const float a = q[0] * ux + q[1] * uy, b = -q[0] * uy + q[1] * ux;
        a0 = std::min(a0, a); a1 = std::max(a1, a);
        b0 = std::min(b0, b); b1 = std::max(b1, b);
      }
    a0 -= pad; a1 += pad; b0 -= pad; b1 += pad;
    GpuInstance g = proto;
    g.corner_px[0] = a0 * ux - b0 * uy;
    g.corner_px[1] = a0 * uy + b0 * ux;
    g.edges_px[0] = (a1 - a0) * ux;
    g.edges_px[1] = (a1 - a0) * uy;
    g.edges_px[2] = -(b1 - b0) * uy;
    g.edges_px[3] = (b1 - b0) * ux;
    g.segments = s0 | (s1 << 8);
    out.push_back(g);
  }
}
// The largest divisor s of N - 1 such that the polyline through particles 0, s, 2s, ...
// passes within `tol` px of every skipped particle (body and shadow); 1 if none.
int coarsest_stride(const float* pts, int N, bool shadows, float tol) {
  for (int s = N - 1; s > 1; --s) {
    if ((N - 1) % s != 0) continue;
    bool ok = true;
    for (int pass = 0; pass < (shadows ? 2 : 1) && ok; ++pass)
      for (int k = 0; k + s < N && ok; k += s) {
        const float* a = pts + 4 * (pass * N + k);
        const float* b = a + 4 * s;
        const float ux = b[0] - a[0], uy = b[1] - a[1], l2 = std::max(ux * ux + uy * uy, 1e-12f);
        for (int j = 1; j < s && ok; ++j) {
          const float* q = a + 4 * j;
          const float t = std::clamp(((q[0] - a[0]) * ux + (q[1] - a[1]) * uy) / l2, 0.0f, 1.0f);
          const float ex = q[0] - a[0] - t * ux, ey = q[1] - a[1] - t * uy;
          ok = ex * ex + ey * ey < tol * tol;
        }
      }
    if (ok) return s;
  }
  return 1;
}
}  // namespace

void project_cells(const std::vector<float>& pos, const std::vector<Instance>& instances, const CapsuleParams& p,
                   std::vector<float>& points, std::vector<GpuInstance>& out) {
  const Camera& cam = *p.camera;
  const int N = p.N;
  const float R = p.radius, scale = cam.proj_y * p.viewport[3] * 0.5f;
  const Eigen::Vector3f L = light_direction();
  const float ox = -L.x() / L.z() * R, oy = -L.y() / L.z() * R;  // shadow of the axis (height R)
  points.resize(instances.size() * 2 * static_cast<size_t>(N) * 4);
  out.clear();
  out.reserve(instances.size());
  const Eigen::Matrix4f& VP = cam.view_proj;
  const float vx0 = p.viewport[0], vy0 = p.viewport[1], vx1 = vx0 + p.viewport[2], vy1 = vy0 + p.viewport[3];
  size_t slots = 0;
  for (const Instance& in : instances) {
    float* dst = &points[slots * 2 * static_cast<size_t>(N) * 4];
    float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f, rmax = 0, seg_px = 0;
    bool behind = false;
    for (int k = 0; k < (p.shadows ? 2 * N : N); ++k) {
      const int i = k % N;
      const float* w = &pos[(static_cast<size_t>(in.cell) * N + i) * 2];
      Eigen::Vector4f q(w[0] + in.shift[0], w[1] + in.shift[1], R, 1.0f);
      if (k >= N) q = Eigen::Vector4f(q.x() + ox, q.y() + oy, 0.0f, 1.0f);
      Eigen::Vector4f c = VP * q;
      if (c.w() <= 1e-6f) { behind = true; break; }
      const float sx = p.viewport[0] + (c.x() / c.w() + 1) * 0.5f * p.viewport[2];
      const float sy = p.viewport[1] + (c.y() / c.w() + 1) * 0.5f * p.viewport[3];
      const float r = R * scale / c.w();
      dst[4 * k] = sx;
      dst[4 * k + 1] = sy;
      dst[4 * k + 2] = r;
      dst[4 * k + 3] = 0;
      if (k > 0 && k < N) {
        const float dx = sx - dst[4 * k - 4], dy = sy - dst[4 * k - 3];
        seg_px += std::sqrt(dx * dx + dy * dy);  // not hypot: its overflow care costs 4% of a 10k-cell frame
      }
      x0 = std::min(x0, sx); x1 = std::max(x1, sx);
      y0 = std::min(y0, sy); y1 = std::max(y1, sy);
      rmax = std::max(rmax, r);
    }
    if (behind) continue;
    // Coverage reaches 0.5 px beyond the radius (at least 0.5 px); shadows are softer.
    const float pad = std::max(rmax, 0.5f) * (p.shadows ? 2.0f : 1.0f) + 0.75f;
    if (x1 + pad < vx0 || x0 - pad > vx1 || y1 + pad < vy0 || y0 - pad > vy1) continue;  // off screen
    // Chunks of 3 segments when segments are long against the pad (less area, a shorter
    // loop per pixel); one quad per cell when the cell is only a few pixels long, and then
    // the polyline through every `stride`-th particle if that moves no point by 0.2 px.
    seg_px /= static_cast<float>(std::max(N - 1, 1));
    const int per_chunk = seg_px > 1.5f * pad ? 3 : N - 1;
    const int stride = per_chunk == N - 1 ? coarsest_stride(dst, N, p.shadows, 0.2f) : 1;
    for (int pass = 0; pass < (p.shadows ? 2 : 1); ++pass)  // w: 1 / |segment|^2 (px), for the shader
      for (int i = 0; i + stride < N; i += stride) {
        float* q = dst + 4 * (pass * N + i);
        const float dx = q[4 * stride] - q[0], dy = q[4 * stride + 1] - q[1];
        q[3] = 1.0f / std::max(dx * dx + dy * dy, 1e-6f);
      }
    GpuInstance g{};
    g.index = static_cast<int32_t>(slots);
    g.cell = in.cell;
    g.lead = in.lead;
    add_chunks(dst, N, p.shadows, per_chunk, pad, g, out);
    if (stride > 1) out.back().segments |= stride << 16;
    ++slots;
  }
  points.resize(slots * 2 * static_cast<size_t>(N) * 4);
}

void CapsulePass::create() {
  const std::string fragment = std::string(kFragmentHead) + kCellShadingGlsl + kFragmentBody;
  prog_ = compile_program("capsule", kVertex, fragment.c_str());
  glUseProgram(prog_);
  glUniform1i(glGetUniformLocation(prog_, "points"), 0);
  glUniform1i(glGetUniformLocation(prog_, "colours"), 1);
}

void CapsulePass::destroy() {
  if (prog_) glDeleteProgram(prog_);
  prog_ = 0;
}

void CapsulePass::draw(const CellBuffers& cells, const CapsuleParams& p) const {
  if (cells.instances() == 0) return;
  glUseProgram(prog_);
  const Camera& cam = *p.camera;
  glUniformMatrix4fv(glGetUniformLocation(prog_, "invVP"), 1, GL_FALSE, cam.inv_view_proj.data());
  glUniform4fv(glGetUniformLocation(prog_, "viewport"), 1, p.viewport);
  glUniform1i(glGetUniformLocation(prog_, "N"), p.N);
  glUniform1i(glGetUniformLocation(prog_, "shaded"), p.shaded ? 1 : 0);
  glUniform1i(glGetUniformLocation(prog_, "shadows"), p.shadows ? 1 : 0);
  glUniform1f(glGetUniformLocation(prog_, "shadow_alpha"), p.shadow_alpha);
  const Eigen::Vector3f l = (cam.view.block<3, 3>(0, 0) * light_direction()).normalized();
  glUniform3f(glGetUniformLocation(prog_, "light"), l.x(), l.y(), l.z());
  glUniform4fv(glGetUniformLocation(prog_, "clip_rect"), 1, p.clip);
  glUniform1i(glGetUniformLocation(prog_, "clip_mode"), p.clip[2] > p.clip[0] ? p.clip_mode : 0);
  glUniform1f(glGetUniformLocation(prog_, "axis_z"), p.radius);
  glBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  cells.bind();
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, cells.instances());
  glBindVertexArray(0);
}

}  // namespace myxo::render::detail
