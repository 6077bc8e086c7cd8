#include "shadow_volume.h"

#include <algorithm>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

namespace frameplan::render::shadows {

void VolumeBuilder::setup(const ShadowGeometry& geometry) {
  mesh_ = geometry.mesh;
  adjacency_ = geometry.adjacency;
  two_sided_ = !geometry.adjacency->closed_and_oriented();
  edges_ = make_silhouette_edges(*geometry.mesh, *geometry.adjacency);
  instances_.clear();
  for (const ObjectInstance& o : geometry.objects) {
    Instance inst;
    inst.positions.reserve(mesh_->positions.size());
    for (const glm::vec3& p : mesh_->positions) {
      inst.positions.push_back(glm::vec3(o.world_from_object * glm::vec4(p, 1.0f)));
    }
    inst.planes = make_face_planes(inst.positions, mesh_->triangles);
    instances_.push_back(std::move(inst));
  }
  // Per instance: each edge at most 2 quads (6 vertices each), each face two caps.
  max_vertices_ = instances_.size() * (12 * edges_.f0.size() + 6 * mesh_->triangles.size());
  lit_.reserve(mesh_->triangles.size() + 4);
  silhouette_.reserve(edges_.f0.size());
}

std::int64_t VolumeBuilder::build(glm::vec3 light, SilhouetteKernel kernel, float extrude_length,
                                  std::vector<glm::vec4>& out) {
  std::int64_t silhouette_edges = 0;
  const bool finite = extrude_length > 0.0f;
  auto far_point = [&](const glm::vec3& p) {
    const glm::vec3 d = p - light;
    if (!finite) return glm::vec4(d, 0.0f);
    const float len = glm::length(d);
    return glm::vec4(len > 0.0f ? p + d * (extrude_length / len) : p, 1.0f);
  };
  const std::vector<Edge>& edges = adjacency_->edges;
  for (const Instance& inst : instances_) {
    extract_silhouette(kernel, inst.planes, edges_, light, two_sided_, lit_, silhouette_);
    silhouette_edges += static_cast<std::int64_t>(silhouette_.size());
    for (const SilhouetteEdge& s : silhouette_) {
      const Edge& e = edges[s.edge];
      // The quad runs a -> b in the capping faces' winding.
      const glm::vec3 a = inst.positions[s.multiplicity > 0 ? e.v0 : e.v1];
      const glm::vec3 b = inst.positions[s.multiplicity > 0 ? e.v1 : e.v0];
      const glm::vec4 fa = far_point(a), fb = far_point(b);
      const int times = s.multiplicity > 0 ? s.multiplicity : -s.multiplicity;
      for (int k = 0; k < times; ++k) {
        out.push_back(glm::vec4(b, 1.0f));
        out.push_back(glm::vec4(a, 1.0f));
        out.push_back(fa);
        out.push_back(glm::vec4(b, 1.0f));
        out.push_back(fa);
        out.push_back(fb);
      }
    }
    const std::size_t faces = mesh_->triangles.size();
    for (std::size_t f = 0; f < faces; ++f) {
      const bool lit = lit_[f] != 0;
      if (!lit && !two_sided_) continue;
      const auto& t = mesh_->triangles[f];
      // Oriented towards the light: an unlit face (two-sided mode) is flipped.
      const glm::vec3 p0 = inst.positions[t[0]];
      const glm::vec3 p1 = inst.positions[lit ? t[1] : t[2]];
      const glm::vec3 p2 = inst.positions[lit ? t[2] : t[1]];
      out.push_back(glm::vec4(p0, 1.0f));
      out.push_back(glm::vec4(p1, 1.0f));
      out.push_back(glm::vec4(p2, 1.0f));
      out.push_back(far_point(p0));
      out.push_back(far_point(p2));
      out.push_back(far_point(p1));
    }
  }
  return silhouette_edges;
}

VolumeRasterizer::~VolumeRasterizer() {
  if (gl_ == nullptr) return;
  if (vbo_) gl_->DeleteBuffers(1, &vbo_);
  if (vao_) gl_->DeleteVertexArrays(1, &vao_);
  if (program_) gl_->DeleteProgram(program_);
}

void VolumeRasterizer::setup(const gl::Functions& gl, std::size_t max_vertices) {
  gl_ = &gl;
  if (program_ == 0) program_ = build_program(gl, kPositionVertex, kEmptyFragment, "shadow volume");
  if (vao_ == 0) gl.GenVertexArrays(1, &vao_);
  if (vbo_ == 0) gl.GenBuffers(1, &vbo_);
  capacity_ = std::max<std::size_t>(max_vertices, 3);
  gl.BindVertexArray(vao_);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(capacity_ * sizeof(glm::vec4)), nullptr,
                GL_DYNAMIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(glm::vec4), nullptr);
  gl.BindVertexArray(0);
}

void VolumeRasterizer::upload(const std::vector<glm::vec4>& vertices, std::size_t offset) {
  if (vertices.empty()) return;
  const std::size_t count = std::min(vertices.size(), capacity_ - std::min(offset, capacity_));
  gl_->BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl_->BufferSubData(GL_ARRAY_BUFFER, static_cast<GLintptr>(offset * sizeof(glm::vec4)),
                     static_cast<GLsizeiptr>(count * sizeof(glm::vec4)), vertices.data());
}

void VolumeRasterizer::begin_depth_fail(GLenum func, GLint ref, GLuint mask, GLuint write_mask) {
  const gl::Functions& gl = *gl_;
  gl.UseProgram(program_);
  gl.BindVertexArray(vao_);
  gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  gl.DepthMask(GL_FALSE);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  gl.Enable(GL_DEPTH_CLAMP);
  // Caps coincide with the casters' own surfaces: push the volume a little away from the
  // eye so a lit surface's own cap fails the depth test the same way on every pixel.
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(0.05f, 8.0f);
  gl.Enable(GL_STENCIL_TEST);
  gl.StencilMask(write_mask);
  gl.StencilFunc(func, ref, mask);
  // Depth fail (Carmack's reverse): back faces behind the scene count up, front faces down.
  gl.StencilOpSeparate(GL_BACK, GL_KEEP, GL_INCR_WRAP, GL_KEEP);
  gl.StencilOpSeparate(GL_FRONT, GL_KEEP, GL_DECR_WRAP, GL_KEEP);
}

void VolumeRasterizer::draw(std::size_t first, std::size_t count) {
  if (count == 0) return;
  gl_->DrawArrays(GL_TRIANGLES, static_cast<GLint>(first), static_cast<GLsizei>(count));
}

void VolumeRasterizer::end() {
  const gl::Functions& gl = *gl_;
  gl.Disable(GL_DEPTH_CLAMP);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.Enable(GL_CULL_FACE);
  gl.BindVertexArray(0);
}

void VolumeRasterizer::count_depth_fail(const std::vector<glm::vec4>& vertices,
                                        std::size_t max_count, ShadowCounters& counters) {
  upload(vertices);
  begin_depth_fail();
  draw(0, std::min(vertices.size(), max_count));
  end();
  counters.draw_calls += 1;
  counters.triangles += static_cast<std::int64_t>(vertices.size() / 3);
  counters.shadow_volume_triangles += static_cast<std::int64_t>(vertices.size() / 3);
}

}  // namespace frameplan::render::shadows
