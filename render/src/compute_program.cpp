#include "compute_program.h"

#include <stdexcept>
#include <string>

namespace frameplan::render {

GLuint build_compute_program(const gl::Functions& gl, const char* source, const char* name) {
  const GLuint shader = gl.CreateShader(GL_COMPUTE_SHADER);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
    gl.DeleteShader(shader);
    throw std::runtime_error(std::string("compute shader ") + name + " does not compile: " + log);
  }
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, shader);
  gl.LinkProgram(program);
  gl.DetachShader(program, shader);
  gl.DeleteShader(shader);
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
    gl.DeleteProgram(program);
    throw std::runtime_error(std::string("compute program ") + name + " does not link: " + log);
  }
  return program;
}

GLint uniform(const gl::Functions& gl, GLuint program, const char* name, const char* program_name) {
  const GLint location = gl.GetUniformLocation(program, name);
  if (location < 0) {
    throw std::logic_error(std::string("program ") + program_name + " has no active uniform " + name);
  }
  return location;
}

}  // namespace frameplan::render
