#include "gl_util.h"

#include <stdexcept>
#include <string>

#include "../gl_program.h"

namespace frameplan::render::shadows {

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

void draw_scene(const gl::Functions& gl, const ShadowGeometry& g) {
  if (!g.objects.empty()) {
    if (g.adjacency != nullptr && g.adjacency->closed_and_oriented()) {
      gl.Enable(GL_CULL_FACE);
    } else {
      gl.Disable(GL_CULL_FACE);
    }
    gl.BindVertexArray(g.mesh_vao);
    gl.DrawElementsInstanced(GL_TRIANGLES, g.mesh_index_count, GL_UNSIGNED_INT, nullptr,
                             static_cast<GLsizei>(g.objects.size()));
  }
  gl.Enable(GL_CULL_FACE);
  gl.BindVertexArray(g.room_vao);
  gl.DrawElementsInstanced(GL_TRIANGLES, g.room_index_count, GL_UNSIGNED_INT, nullptr, 1);
}

void draw_casters(const gl::Functions& gl, const ShadowGeometry& g) {
  if (g.objects.empty()) return;
  gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(g.mesh_vao);
  gl.DrawElementsInstanced(GL_TRIANGLES, g.mesh_index_count, GL_UNSIGNED_INT, nullptr,
                           static_cast<GLsizei>(g.objects.size()));
}

}  // namespace frameplan::render::shadows
