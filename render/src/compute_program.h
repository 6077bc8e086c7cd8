// Compute programs for the GPU simulation paths (private to render/src). Vertex and
// fragment programs use shadows::build_program (shadows/gl_util.h); this is its compute
// counterpart, with the same error style.
#pragma once

#include <cstddef>

#include "gl_functions.h"

namespace frameplan::render {

// Compiles and links a GLSL compute shader; throws std::runtime_error naming `name` with
// the compiler's or linker's log.
GLuint build_compute_program(const gl::Functions& gl, const char* source, const char* name);

// Uniform location that must exist (a missing one is a programming error): throws
// std::logic_error naming the program and the uniform.
GLint uniform(const gl::Functions& gl, GLuint program, const char* name, const char* program_name);

// Work groups of `local` invocations covering `n` items.
inline GLuint groups_for(std::size_t n, std::size_t local) {
  return static_cast<GLuint>((n + local - 1) / local);
}

}  // namespace frameplan::render
