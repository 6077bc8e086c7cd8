// Compiling and linking GLSL programs (the gl room, docs/design.md): the one place that
// does it, for the renderer's passes, the shadow algorithms, the quality groupings, the
// particle renderer and the compute shaders (build_compute_program).
#pragma once

#include <initializer_list>

#include "gl_functions.h"

namespace frameplan::render {

// Compiles one stage; `header`, when given, is prepended as its own source string (e.g.
// "#version 450 core\n#define ..."). Throws std::runtime_error "shader <name> does not
// compile: <log>".
GLuint compile_shader(const gl::Functions& gl, GLenum type, const char* source, const char* name,
                      const char* header = nullptr);

// Links `shaders` and detaches them (the caller still owns and deletes them). Throws
// std::runtime_error "program <name> does not link: <log>".
GLuint link_program(const gl::Functions& gl, std::initializer_list<GLuint> shaders, const char* name);

// A vertex and a fragment stage compiled and linked; throws as the two above, naming `name`.
GLuint build_program(const gl::Functions& gl, const char* vertex, const char* fragment, const char* name);

}  // namespace frameplan::render
