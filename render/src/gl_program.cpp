#include "gl_program.h"

#include <stdexcept>
#include <string>

namespace frameplan::render {

GLuint compile_shader(const gl::Functions& gl, GLenum type, const char* source, const char* name,
                      const char* header) {
  const GLuint shader = gl.CreateShader(type);
  const char* sources[2] = {header, source};
  if (header != nullptr) {
    gl.ShaderSource(shader, 2, sources, nullptr);
  } else {
    gl.ShaderSource(shader, 1, &source, nullptr);
  }
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
    gl.DeleteShader(shader);
    throw std::runtime_error(std::string("shader ") + name + " does not compile: " + log);
  }
  return shader;
}

GLuint link_program(const gl::Functions& gl, std::initializer_list<GLuint> shaders, const char* name) {
  const GLuint program = gl.CreateProgram();
  for (const GLuint s : shaders) gl.AttachShader(program, s);
  gl.LinkProgram(program);
  for (const GLuint s : shaders) gl.DetachShader(program, s);
  GLint ok = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
    gl.DeleteProgram(program);
    throw std::runtime_error(std::string("program ") + name + " does not link: " + log);
  }
  return program;
}

GLuint build_program(const gl::Functions& gl, const char* vertex, const char* fragment,
                     const char* name) {
  const GLuint vs = compile_shader(gl, GL_VERTEX_SHADER, vertex, name);
  GLuint fs = 0;
  try {
    fs = compile_shader(gl, GL_FRAGMENT_SHADER, fragment, name);
    const GLuint program = link_program(gl, {vs, fs}, name);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    return program;
  } catch (...) {
    gl.DeleteShader(vs);
    if (fs != 0) gl.DeleteShader(fs);
    throw;
  }
}

}  // namespace frameplan::render
