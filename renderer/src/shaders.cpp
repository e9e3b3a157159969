// Compiling and linking the renderer's GLSL programs (their sources are in shaders.hpp).
#include <fmt/format.h>

#include "shaders.hpp"

namespace storey::renderer::detail {
namespace {

GLuint compile_shader(GLenum type, const char* source, std::string* error) {
  GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    *error = fmt::format("shader does not compile: {}", log);
    glDeleteShader(shader);
    return 0;
  }
  return shader;
}

}  // namespace

GLuint link_program(const char* vertex, const char* fragment, std::string* error) {
  const GLuint vs = compile_shader(GL_VERTEX_SHADER, vertex, error);
  if (vs == 0) return 0;
  const GLuint fs = compile_shader(GL_FRAGMENT_SHADER, fragment, error);
  if (fs == 0) {
    glDeleteShader(vs);
    return 0;
  }
  GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    *error = fmt::format("shader program does not link: {}", log);
    glDeleteProgram(program);
    return 0;
  }
  return program;
}

}  // namespace storey::renderer::detail
