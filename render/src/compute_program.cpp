#include "compute_program.h"

#include "gl_program.h"

#include <stdexcept>
#include <string>

namespace frameplan::render {

GLuint build_compute_program(const gl::Functions& gl, const char* source, const char* name) {
  const GLuint shader = compile_shader(gl, GL_COMPUTE_SHADER, source, name);
  try {
    const GLuint program = link_program(gl, {shader}, name);
    gl.DeleteShader(shader);
    return program;
  } catch (...) {
    gl.DeleteShader(shader);
    throw;
  }
}

GLint uniform(const gl::Functions& gl, GLuint program, const char* name, const char* program_name) {
  const GLint location = gl.GetUniformLocation(program, name);
  if (location < 0) {
    throw std::logic_error(std::string("program ") + program_name + " has no active uniform " + name);
  }
  return location;
}

}  // namespace frameplan::render
