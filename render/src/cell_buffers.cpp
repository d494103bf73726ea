#include "cell_buffers.hpp"

namespace myxo::render::detail {

void CellBuffers::create() {
  pts_.create(GL_RGBA32F);
  col_.create(GL_RGBA8);
  glGenVertexArrays(1, &vao_);
}

void CellBuffers::destroy() {
  pts_.destroy();
  col_.destroy();
  if (vao_) glDeleteVertexArrays(1, &vao_);
  vao_ = 0;
}

void CellBuffers::upload(const std::vector<float>& points, const std::vector<uint8_t>& colours) {
  pts_.upload(points.data(), points.size() * sizeof(float));
  col_.upload(colours.data(), colours.size());
}

void CellBuffers::bind() const {
  glBindVertexArray(vao_);
  pts_.bind(0);
  col_.bind(1);
}

}  // namespace myxo::render::detail
