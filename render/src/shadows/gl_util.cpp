#include "gl_util.h"

#include <stdexcept>
#include <string>

#include "../gl_program.h"

namespace frameplan::render::shadows {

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

GLuint make_distance_array_texture(const gl::Functions& gl, int size) {
  GLuint texture = 0;
  gl.GenTextures(1, &texture);
  gl.BindTexture(GL_TEXTURE_2D_ARRAY, texture);
  gl.TexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_R32F, size, size, 6);
  gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
  return texture;
}

}  // namespace frameplan::render::shadows
