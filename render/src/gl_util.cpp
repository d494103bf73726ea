#include "gl_util.hpp"

#include <stdexcept>
#include <vector>

namespace myxo::render::detail {
namespace {
GLuint compile(GLenum type, const char* name, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::vector<char> log(4096);
    glGetShaderInfoLog(s, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteShader(s);
    throw std::runtime_error(std::string("render: shader ") + name + " failed to compile: " + log.data());
  }
  return s;
}
}  // namespace

GLuint compile_program(const char* name, const char* vertex_src, const char* fragment_src) {
  GLuint vs = compile(GL_VERTEX_SHADER, name, vertex_src);
  GLuint fs = compile(GL_FRAGMENT_SHADER, name, fragment_src);
  GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::vector<char> log(4096);
    glGetProgramInfoLog(p, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteProgram(p);
    throw std::runtime_error(std::string("render: program ") + name + " failed to link: " + log.data());
  }
  return p;
}

void check_gl(const char* where) {
  GLenum e = glGetError();
  if (e != GL_NO_ERROR)
    throw std::runtime_error(std::string("render: GL error 0x") + std::to_string(e) + " in " + where);
}

void TextureBuffer::create(GLenum internal_format) {
  format = internal_format;
  glGenBuffers(1, &buffer);
  glGenTextures(1, &texture);
}

void TextureBuffer::upload(const void* data, size_t bytes) {
  glBindBuffer(GL_TEXTURE_BUFFER, buffer);
  if (bytes > capacity) {
    capacity = bytes;
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STREAM_DRAW);
    glBindTexture(GL_TEXTURE_BUFFER, texture);
    glTexBuffer(GL_TEXTURE_BUFFER, format, buffer);
  } else if (bytes > 0) {
    glBufferSubData(GL_TEXTURE_BUFFER, 0, static_cast<GLsizeiptr>(bytes), data);
  }
}

void TextureBuffer::bind(int unit) const {
  glActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + unit));
  glBindTexture(GL_TEXTURE_BUFFER, texture);
}

void TextureBuffer::destroy() {
  if (texture) glDeleteTextures(1, &texture);
  if (buffer) glDeleteBuffers(1, &buffer);
  texture = buffer = 0;
  capacity = 0;
}

}  // namespace myxo::render::detail
