#pragma once
// Shader compilation and small GL helpers; every failure throws std::runtime_error.
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

namespace myxo::render::detail {

GLuint compile_program(const char* name, const char* vertex_src, const char* fragment_src);
void check_gl(const char* where);  // throws if glGetError() != GL_NO_ERROR

// A texture buffer object (float or byte texels) that can grow.
struct TextureBuffer {
  GLuint buffer = 0, texture = 0;
  GLenum format = GL_RG32F;
  size_t capacity = 0;
  void create(GLenum internal_format);
  void upload(const void* data, size_t bytes);
  void bind(int unit) const;
  void destroy();
};

}  // namespace myxo::render::detail
