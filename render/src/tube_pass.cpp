#include "tube_pass.hpp"

namespace myxo::render::detail {
namespace {
const char* kVertex = R"(#version 330 core
layout(location = 0) in vec4 bbox;
layout(location = 1) in vec2 shift;
layout(location = 2) in ivec2 cell_lead;
uniform mat4 VP;
uniform float R;
uniform vec2 ndc_pad;
flat out ivec2 v_cell_lead;
flat out vec2 v_shift;
flat out vec3 v_centre;
flat out float v_extent;
void main() {
  // Screen-space rectangle covering the projected 3D bounding box.
  vec2 lo = vec2(1e30), hi = vec2(-1e30);
  bool behind = false;
  for (int i = 0; i < 8; ++i) {
    vec3 p = vec3((i & 1) != 0 ? bbox.z + R : bbox.x - R, (i & 2) != 0 ? bbox.w + R : bbox.y - R,
                  (i & 4) != 0 ? 2.0 * R : 0.0);
    vec4 q = VP * vec4(p + vec3(shift, 0.0), 1.0);
    if (q.w <= 1e-6) behind = true;
    vec2 n = q.xy / q.w;
    lo = min(lo, n);
    hi = max(hi, n);
  }
  vec2 c = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  v_cell_lead = cell_lead;
  v_shift = shift;
  v_centre = vec3(0.5 * (bbox.xy + bbox.zw), R);
  v_extent = 0.5 * length(bbox.zw - bbox.xy) + 2.0 * R;
  gl_Position = behind ? vec4(2.0, 2.0, 0.0, 1.0) : vec4(mix(lo - ndc_pad, hi + ndc_pad, c), 0.0, 1.0);
}
)";

const char* kFragment = R"(#version 330 core
uniform samplerBuffer positions;
uniform samplerBuffer colours;
uniform mat4 VP;
uniform mat4 invVP;
uniform vec4 viewport;
uniform int N;
uniform float R;
uniform vec2 footprint;  // pixel size = x + y * t
uniform vec4 clip_rect;
flat in ivec2 v_cell_lead;
flat in vec2 v_shift;
flat in vec3 v_centre;
flat in float v_extent;
out vec4 frag;

float sphere_hit(vec3 ro, vec3 rd, vec3 c, float r) {
  vec3 oc = ro - c;
  float b = dot(rd, oc), h = b * b - (dot(oc, oc) - r * r);
  return h > 0.0 ? -b - sqrt(h) : -1.0;
}

float cap_hit(vec3 ro, vec3 rd, vec3 pa, vec3 pb, float ra) {  // Inigo Quilez
  vec3 ba = pb - pa, oa = ro - pa;
  float baba = dot(ba, ba), bard = dot(ba, rd), baoa = dot(ba, oa);
  float rdoa = dot(rd, oa), oaoa = dot(oa, oa);
  float a = baba - bard * bard, b = baba * rdoa - baoa * bard;
  float c = baba * oaoa - baoa * baoa - ra * ra * baba;
  float h = b * b - a * c;
  if (a > 1e-6 * baba) {
    if (h < 0.0) return -1.0;
    float t = (-b - sqrt(h)) / a;
    float y = baoa + t * bard;
    if (y > 0.0 && y < baba) return t;
    return sphere_hit(ro, rd, y <= 0.0 ? pa : pb, ra);
  }
  float t1 = sphere_hit(ro, rd, pa, ra), t2 = sphere_hit(ro, rd, pb, ra);  // ray along the axis
  if (t1 < 0.0) return t2;
  if (t2 < 0.0) return t1;
  return min(t1, t2);
}

void main() {
  vec2 ndc = (gl_FragCoord.xy - viewport.xy) / viewport.zw * 2.0 - 1.0;
  vec4 n4 = invVP * vec4(ndc, -1.0, 1.0), f4 = invVP * vec4(ndc, 1.0, 1.0);
  vec3 ro0 = n4.xyz / n4.w, rd = normalize(f4.xyz / f4.w - ro0);
  ro0 -= vec3(v_shift, 0.0);
  int base = v_cell_lead.x * N;
  // Move the ray origin to just before the cell (float precision).
  float t0 = max(dot(v_centre - ro0, rd) - v_extent, 0.0);
  vec3 ro = ro0 + rd * t0;
  float hit_t = 1e30, best_cov = 0.0, best_t = 0.0;
  int hit_seg = -1, cov_seg = 0;
  vec3 cov_n = vec3(0, 0, 1);
  vec3 a = vec3(texelFetch(positions, base).xy, R);
  for (int i = 1; i < N; ++i) {
    vec3 b = vec3(texelFetch(positions, base + i).xy, R);
    vec3 ba = b - a, oa = ro - a;
    float baba = max(dot(ba, ba), 1e-12), bard = dot(ba, rd), baoa = dot(ba, oa), rdoa = dot(rd, oa);
    float den = baba - bard * bard;
    float s = den > 1e-9 ? clamp((baoa - rdoa * bard) / den, 0.0, 1.0) : 0.0;
    float t = s * bard - rdoa;
    vec3 q = oa + rd * t - ba * s;
    float d = length(q);
    float px = footprint.x + footprint.y * (t0 + t);
    float cov = clamp((R - d) / px + 0.5, 0.0, 1.0);
    if (cov > best_cov) { best_cov = cov; best_t = t; cov_seg = i - 1; cov_n = d > 0.0 ? q / d : vec3(0, 0, 1); }
    if (d < R) {
      float th = cap_hit(ro, rd, a, b, R);
      if (th > 0.0 && th < hit_t) { hit_t = th; hit_seg = i - 1; }
    }
    a = b;
  }
  if (best_cov <= 0.0) discard;
  vec3 p, nrm;
  int seg;
  if (hit_seg >= 0) {
    seg = hit_seg;
    p = ro + rd * hit_t;
    vec3 pa = vec3(texelFetch(positions, base + seg).xy, R);
    vec3 pb = vec3(texelFetch(positions, base + seg + 1).xy, R);
    vec3 ba = pb - pa, pp = p - pa;
    float h = clamp(dot(pp, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
    nrm = normalize(pp - h * ba);
  } else {
    seg = cov_seg;
    p = ro + rd * best_t;
    nrm = cov_n;
  }
  vec3 world = p + vec3(v_shift, 0.0);
  if (clip_rect.z > clip_rect.x &&
      (world.x < clip_rect.x || world.x >= clip_rect.z || world.y < clip_rect.y || world.y >= clip_rect.w))
    discard;
  vec3 c = texelFetch(colours, v_cell_lead.x * (N - 1) + seg).rgb;
  vec3 lead = vec3(texelFetch(positions, base + (v_cell_lead.y != 0 ? 0 : N - 1)).xy, R);
  float tip = 1.0 - smoothstep(0.9 * R, 1.8 * R, length(p - lead));
  c *= 1.0 - 0.3 * tip;
  vec3 L = normalize(vec3(-0.40, -0.35, 0.85));
  float diff = max(dot(nrm, L), 0.0);
  float spec = pow(max(dot(reflect(-L, nrm), -rd), 0.0), 40.0);
  vec3 col = c * (0.42 + 0.62 * diff) + vec3(0.25 * spec);
  vec4 clip = VP * vec4(world, 1.0);
  gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
  frag = vec4(min(col, vec3(1.0)), best_cov);
}
)";

const char* kFloorVertex = R"(#version 330 core
uniform mat4 VP;
uniform vec4 rect;
out vec2 world;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  world = mix(rect.xy, rect.zw, c);
  gl_Position = VP * vec4(world, 0.0, 1.0);
}
)";

const char* kFloorFragment = R"(#version 330 core
uniform vec4 box;
in vec2 world;
out vec4 frag;
void main() {
  bool inside = box.z <= box.x ||
      (world.x >= box.x && world.x <= box.z && world.y >= box.y && world.y <= box.w);
  vec3 c = inside ? vec3(0.90, 0.90, 0.88) : vec3(0.80, 0.80, 0.79);
  vec2 g = abs(fract(world / 10.0 + 0.5) - 0.5) * 10.0 / max(fwidth(world), vec2(1e-6));
  float line = 1.0 - clamp(min(g.x, g.y) - 0.5, 0.0, 1.0);
  float fade = 0.6 * clamp(1.5 - 2.0 * length(fwidth(world)), 0.0, 1.0);  // hide moire far away
  c = mix(c, c * 0.9, line * fade);
  frag = vec4(c, 1.0);
}
)";

void set_common(GLuint prog, const TubeParams& p) {
  glUniformMatrix4fv(glGetUniformLocation(prog, "VP"), 1, GL_FALSE, p.camera->view_proj.data());
}
}  // namespace

void TubePass::create() {
  prog_ = compile_program("tube", kVertex, kFragment);
  glUseProgram(prog_);
  glUniform1i(glGetUniformLocation(prog_, "positions"), 0);
  glUniform1i(glGetUniformLocation(prog_, "colours"), 1);
  floor_prog_ = compile_program("floor", kFloorVertex, kFloorFragment);
  glGenVertexArrays(1, &floor_vao_);
}

void TubePass::destroy() {
  if (prog_) glDeleteProgram(prog_);
  if (floor_prog_) glDeleteProgram(floor_prog_);
  if (floor_vao_) glDeleteVertexArrays(1, &floor_vao_);
  prog_ = floor_prog_ = floor_vao_ = 0;
}

void TubePass::draw(const CellBuffers& cells, const TubeParams& p) const {
  if (cells.instances() == 0) return;
  glUseProgram(prog_);
  set_common(prog_, p);
  glUniformMatrix4fv(glGetUniformLocation(prog_, "invVP"), 1, GL_FALSE, p.camera->inv_view_proj.data());
  glUniform4fv(glGetUniformLocation(prog_, "viewport"), 1, p.viewport);
  glUniform1i(glGetUniformLocation(prog_, "N"), p.N);
  glUniform1f(glGetUniformLocation(prog_, "R"), p.radius);
  glUniform2f(glGetUniformLocation(prog_, "ndc_pad"), 6.0f / p.viewport[2], 6.0f / p.viewport[3]);
  glUniform2f(glGetUniformLocation(prog_, "footprint"), p.camera->px0, p.camera->px1);
  glUniform4fv(glGetUniformLocation(prog_, "clip_rect"), 1, p.clip);
  cells.bind();
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, cells.instances());
  glBindVertexArray(0);
}

void TubePass::draw_floor(const TubeParams& p, const Bounds& floor, const float box[4]) const {
  glUseProgram(floor_prog_);
  set_common(floor_prog_, p);
  glUniform4f(glGetUniformLocation(floor_prog_, "rect"), static_cast<float>(floor.x0), static_cast<float>(floor.y0),
              static_cast<float>(floor.x1), static_cast<float>(floor.y1));
  glUniform4fv(glGetUniformLocation(floor_prog_, "box"), 1, box);
  glBindVertexArray(floor_vao_);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glBindVertexArray(0);
}

}  // namespace myxo::render::detail
