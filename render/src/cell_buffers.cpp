#include "cell_buffers.hpp"

#include <cstddef>

namespace myxo::render::detail {

void CellBuffers::create() {
  pts_.create(GL_RGBA32F);
  col_.create(GL_RGBA8);
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  const auto stride = static_cast<GLsizei>(sizeof(GpuInstance));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GpuInstance, corner_px)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GpuInstance, edges_px)));
  glEnableVertexAttribArray(2);
  glVertexAttribIPointer(2, 4, GL_INT, stride, reinterpret_cast<void*>(offsetof(GpuInstance, index)));
  for (GLuint a = 0; a < 3; ++a) glVertexAttribDivisor(a, 1);
  glBindVertexArray(0);
}

void CellBuffers::destroy() {
  pts_.destroy();
  col_.destroy();
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  vbo_ = vao_ = 0;
}

void CellBuffers::upload(const std::vector<float>& points, const std::vector<uint8_t>& colours,
                         const std::vector<GpuInstance>& instances) {
  pts_.upload(points.data(), points.size() * sizeof(float));
  col_.upload(colours.data(), colours.size());
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  const size_t bytes = instances.size() * sizeof(GpuInstance);
  if (bytes > vbo_capacity_) {
    vbo_capacity_ = bytes;
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), instances.data(), GL_STREAM_DRAW);
  } else if (bytes > 0) {
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes), instances.data());
  }
  count_ = static_cast<int>(instances.size());
}

void CellBuffers::bind() const {
  glBindVertexArray(vao_);
  pts_.bind(0);
  col_.bind(1);
}

}  // namespace myxo::render::detail
