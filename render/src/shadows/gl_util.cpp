#include "gl_util.h"

#include <stdexcept>
#include <string>

namespace frameplan::render::shadows {
namespace {

GLuint compile(const gl::Functions& gl, GLenum type, const char* source, const char* name) {
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
    gl.DeleteShader(shader);
    throw std::runtime_error(std::string("shadows: shader ") + name + " does not compile: " + log);
  }
  return shader;
}

}  // namespace

GLuint build_program(const gl::Functions& gl, const char* vertex, const char* fragment,
                     const char* name) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vertex, name);
  GLuint fs = 0;
  try {
    fs = compile(gl, GL_FRAGMENT_SHADER, fragment, name);
  } catch (...) {
    gl.DeleteShader(vs);
    throw;
  }
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, vs);
  gl.AttachShader(program, fs);
  gl.LinkProgram(program);
  gl.DetachShader(program, vs);
  gl.DetachShader(program, fs);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
    gl.DeleteProgram(program);
    throw std::runtime_error(std::string("shadows: program ") + name + " does not link: " + log);
  }
  return program;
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

GLuint make_distance_cube_texture(const gl::Functions& gl, int size) {
  GLuint texture = 0;
  gl.GenTextures(1, &texture);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, texture);
  gl.TexStorage2D(GL_TEXTURE_CUBE_MAP, 1, GL_R32F, size, size);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, 0);
  return texture;
}

}  // namespace frameplan::render::shadows
