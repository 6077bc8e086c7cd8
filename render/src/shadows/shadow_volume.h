// Shadow volumes built on the CPU (private to render/src/shadows/): the world-space
// casters, their silhouettes per light (silhouette.h) and the closed volume's triangles,
// and the GL side that rasterises them into the stencil with depth-fail counting.
//
// Closed volume (closed, consistently oriented meshes): light cap = the lit faces, side
// quads from the silhouette edges, dark cap = the lit faces again, extruded, reversed.
// Two-sided (open meshes): every face oriented towards the light caps the volume, and the
// edges' multiplicities (-2..2) close it. Extrusion to infinity is w = 0 (drawn with
// GL_DEPTH_CLAMP, so the far plane does not cut it); a finite extrusion (octree_sse, whose
// triangles need bounds) goes `extrude_length` past each vertex.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "frameplan/render/shadow_technique.h"
#include "frameplan/render/shadows/silhouette.h"
#include "gl_util.h"

namespace frameplan::render::shadows {

class VolumeBuilder {
 public:
  void setup(const ShadowGeometry& geometry);
  // Upper bound of the vertices build() writes for one light.
  std::size_t max_vertices() const { return max_vertices_; }
  bool two_sided() const { return two_sided_; }
  std::size_t instance_count() const { return instances_.size(); }

  // Appends the volume of `light` (every instance) to `out` as triangles (vec4, w = 0 at
  // infinity, or finite when extrude_length > 0). Returns the silhouette edges found.
  // `out` must have capacity max_vertices() to avoid allocation.
  std::int64_t build(glm::vec3 light, SilhouetteKernel kernel, float extrude_length,
                     std::vector<glm::vec4>& out);

 private:
  struct Instance {
    std::vector<glm::vec3> positions;  // world space
    FacePlanes planes;                 // world space
  };
  std::vector<Instance> instances_;
  const Mesh* mesh_ = nullptr;
  const EdgeAdjacency* adjacency_ = nullptr;
  SilhouetteEdges edges_;
  bool two_sided_ = false;
  std::size_t max_vertices_ = 0;
  std::vector<std::uint8_t> lit_;
  std::vector<SilhouetteEdge> silhouette_;
};

// Rasterises volume triangles into the stencil of the bound framebuffer.
class VolumeRasterizer {
 public:
  ~VolumeRasterizer();
  void setup(const gl::Functions& gl, std::size_t max_vertices);
  // Uploads `vertices` into the buffer at `offset` vertices (within max_vertices).
  void upload(const std::vector<glm::vec4>& vertices, std::size_t offset = 0);
  // The stencil state of depth-fail counting (two-sided stencil, colour and depth writes
  // off, depth LESS, culling off, depth clamp on, polygon offset away from the eye);
  // `write_mask`/`func`/`ref`/`mask` select which pixels count.
  void begin_depth_fail(GLenum func = GL_ALWAYS, GLint ref = 0, GLuint mask = 0xff,
                        GLuint write_mask = 0xff);
  void draw(std::size_t first, std::size_t count);
  void end();
  // upload + begin_depth_fail + draw (the first `max_count` vertices at most) + end: one
  // light's volumes counted into the stencil; adds the draw call and the triangles.
  void count_depth_fail(const std::vector<glm::vec4>& vertices, std::size_t max_count,
                        ShadowCounters& counters);

 private:
  const gl::Functions* gl_ = nullptr;
  GLuint program_ = 0, vao_ = 0, vbo_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace frameplan::render::shadows
