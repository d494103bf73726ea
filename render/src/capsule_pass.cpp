#include "capsule_pass.hpp"

namespace myxo::render::detail {
namespace {
const char* kVertex = R"(#version 330 core
layout(location = 0) in vec4 bbox;
layout(location = 1) in vec2 shift;
layout(location = 2) in ivec2 cell_lead;
uniform mat4 VP;
uniform float z;
uniform float pad;
uniform vec2 shadow_offset;
out vec2 local;
flat out ivec2 v_cell_lead;
flat out vec2 v_shift;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  local = mix(bbox.xy - pad, bbox.zw + pad, c);
  v_cell_lead = cell_lead;
  v_shift = shift;
  gl_Position = VP * vec4(local + shift + shadow_offset, z, 1.0);
}
)";

const char* kFragment = R"(#version 330 core
uniform samplerBuffer positions;
uniform samplerBuffer colours;
uniform int N;
uniform float R;
uniform vec4 clip_rect;
uniform int shadow;
uniform float shadow_alpha;
uniform vec2 shadow_offset;
in vec2 local;
flat in ivec2 v_cell_lead;
flat in vec2 v_shift;
out vec4 frag;
void main() {
  vec2 world = local + v_shift + shadow_offset;
  if (clip_rect.z > clip_rect.x &&
      (world.x < clip_rect.x || world.x >= clip_rect.z || world.y < clip_rect.y || world.y >= clip_rect.w))
    discard;
  float px = max(length(fwidth(local)) * 0.70710678, 1e-6);
  int base = v_cell_lead.x * N;
  vec2 a = texelFetch(positions, base).xy;
  float best = 1e30;
  int seg = 0;
  for (int i = 1; i < N; ++i) {
    vec2 b = texelFetch(positions, base + i).xy;
    vec2 pa = local - a, ba = b - a;
    float h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
    vec2 d = pa - ba * h;
    float d2 = dot(d, d);
    if (d2 < best) { best = d2; seg = i - 1; }
    a = b;
  }
  float d = sqrt(best);
  if (shadow != 0) {
    float soft = max(R * 0.8, px);
    float cov = 1.0 - smoothstep(R - soft * 0.5, R + soft, d);
    if (cov <= 0.0) discard;
    frag = vec4(0.0, 0.0, 0.0, shadow_alpha * cov);
    return;
  }
  float re = max(R, 0.5 * px);  // keep sub-pixel cells visible, fade by width
  float cov = clamp((re - d) / px + 0.5, 0.0, 1.0) * (R / re);
  if (cov <= 0.0) discard;
  vec3 c = texelFetch(colours, v_cell_lead.x * (N - 1) + seg).rgb;
  // Leading pole: darker tip around the leading particle.
  vec2 lead = texelFetch(positions, base + (v_cell_lead.y != 0 ? 0 : N - 1)).xy;
  float tip = 1.0 - smoothstep(0.9 * R, 1.8 * R, length(local - lead));
  c *= 1.0 - 0.3 * tip;
  // Thin outline (about one pixel), faded out for cells narrower than ~4 px.
  float band = clamp((d - (R - px)) / px + 0.5, 0.0, 1.0) * clamp((R / px - 1.5) * 0.5, 0.0, 1.0);
  c = mix(c, c * 0.55, band);
  frag = vec4(c, cov);
}
)";
}  // namespace

void CapsulePass::create() {
  prog_ = compile_program("capsule", kVertex, kFragment);
  glUseProgram(prog_);
  glUniform1i(glGetUniformLocation(prog_, "positions"), 0);
  glUniform1i(glGetUniformLocation(prog_, "colours"), 1);
}

void CapsulePass::destroy() {
  if (prog_) glDeleteProgram(prog_);
  prog_ = 0;
}

void CapsulePass::draw(const CellBuffers& cells, const FlatParams& p) const {
  if (cells.instances() == 0) return;
  glUseProgram(prog_);
  glUniformMatrix4fv(glGetUniformLocation(prog_, "VP"), 1, GL_FALSE, p.view_proj.data());
  glUniform1i(glGetUniformLocation(prog_, "N"), p.N);
  glUniform1f(glGetUniformLocation(prog_, "R"), p.radius);
  glUniform1f(glGetUniformLocation(prog_, "z"), p.z);
  glUniform1f(glGetUniformLocation(prog_, "pad"), p.pad);
  glUniform4fv(glGetUniformLocation(prog_, "clip_rect"), 1, p.clip);
  glUniform1i(glGetUniformLocation(prog_, "shadow"), p.shadow ? 1 : 0);
  glUniform1f(glGetUniformLocation(prog_, "shadow_alpha"), p.shadow_alpha);
  const float zero[2] = {0, 0};
  glUniform2fv(glGetUniformLocation(prog_, "shadow_offset"), 1, p.shadow ? p.shadow_offset : zero);
  cells.bind();
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, cells.instances());
  glBindVertexArray(0);
}

}  // namespace myxo::render::detail
