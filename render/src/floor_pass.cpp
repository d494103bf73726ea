#include "floor_pass.hpp"

namespace myxo::render::detail {
namespace {
const char* kVertex = R"(#version 330 core
uniform mat4 VP;
uniform vec4 rect;
out vec2 world;
void main() {  // the rectangle and a 1% margin around it, where its edge fades out
  vec2 c = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  vec2 m = 0.01 * (rect.zw - rect.xy);
  world = mix(rect.xy - m, rect.zw + m, c);
  gl_Position = VP * vec4(world, 0.0, 1.0);
}
)";

const char* kFragment = R"(#version 330 core
uniform vec4 rect;
uniform vec4 box;
in vec2 world;
out vec4 frag;
// Coverage of the pixel by the rectangle r (x0, y0, x1, y1): its signed distance to the
// nearest side in pixels (fw: world units per pixel), plus a half pixel. Antialiases the
// edges without multisampling.
float covered(vec4 r, vec2 fw) {
  vec2 d = min(world - r.xy, r.zw - world) / fw;
  return clamp(min(d.x, d.y) + 0.5, 0.0, 1.0);
}
void main() {
  vec2 fw = max(fwidth(world), vec2(1e-6));
  float inside = box.z <= box.x ? 1.0 : covered(box, fw);
  vec3 c = mix(vec3(0.80, 0.80, 0.79), vec3(0.90, 0.90, 0.88), inside);
  vec2 g = abs(fract(world / 10.0 + 0.5) - 0.5) * 10.0 / fw;
  float line = 1.0 - clamp(min(g.x, g.y) - 0.5, 0.0, 1.0);
  float fade = 0.6 * clamp(1.5 - 2.0 * length(fw), 0.0, 1.0);  // no moire far away
  float a = covered(rect, fw);
  frag = vec4(mix(c, c * 0.9, line * fade) * a, a);  // premultiplied over the background
}
)";
}  // namespace

void FloorPass::create() {
  prog_ = compile_program("floor", kVertex, kFragment);
  glGenVertexArrays(1, &vao_);
}

void FloorPass::destroy() {
  if (prog_) glDeleteProgram(prog_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  prog_ = vao_ = 0;
}

void FloorPass::draw(const Camera& cam, const Bounds& floor, const float box[4]) const {
  glUseProgram(prog_);
  glUniformMatrix4fv(glGetUniformLocation(prog_, "VP"), 1, GL_FALSE, cam.view_proj.data());
  glUniform4f(glGetUniformLocation(prog_, "rect"), static_cast<float>(floor.x0), static_cast<float>(floor.y0),
              static_cast<float>(floor.x1), static_cast<float>(floor.y1));
  glUniform4fv(glGetUniformLocation(prog_, "box"), 1, box);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glBindVertexArray(0);
}

}  // namespace myxo::render::detail
