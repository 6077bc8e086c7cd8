// CpuCubeRenderer: the dynamic cube map of reflection.medium rendered on the CPU by a
// multithreaded software rasteriser (thesis RR medium, CLAIMS.md RR / C9: "dynamic cube
// map rendered on the CPU ... uploaded each frame, so the GPU is freed"). No GL here:
// the GL side uploads the bytes this class writes.
//
// What it draws: the room (a cube of edge scene.room_size centred on the origin, seen
// from inside, albedo kRoomAlbedo like the GL renderer's room) and every object (an
// instance of scene.mesh with its world_from_object and albedo), lit by the scene's
// point lights with the GL renderer's model (render/src/shaders.h): ambient * albedo plus,
// per light, Lambert diffuse * color * 1 / (1 + (d / range)^2). Lighting is evaluated
// per vertex (Gouraud, interpolated perspective-correctly); normals are two-sided (a
// normal facing away from the cube's centre is flipped, as the GL shader flips on
// !gl_FrontFacing); no specular, no shadows (a low-resolution reflection source). The
// room's walls are tessellated (kRoomWallSubdivisions^2 quads per wall) so per-vertex
// lighting of the walls follows the lights. Colours are clamped to [0, 1] and written
// as RGBA8 with alpha 255; a pixel no geometry covers (only possible with the centre
// outside the room) is (0, 0, 0, 255).
//
// Output layout: rgba_out holds 6 faces of face_size * face_size RGBA8 texels, in the
// GL face order +X, -X, +Y, -Y, +Z, -Z (GL_TEXTURE_CUBE_MAP_POSITIVE_X + i for face i).
// Within a face the texel at column i, row j (byte offset ((face * n + j) * n + i) * 4,
// n = face_size) is the one GL addresses as s = (i + 0.5) / n, t = (j + 0.5) / n: row 0
// is the first row glTexSubImage2D reads, i.e.
//   glTexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, 0, 0, n, n, GL_RGBA,
//                   GL_UNSIGNED_BYTE, rgba_out.data() + f * n * n * 4)
// for f = 0..5 gives a cube map that samplerCube lookups with direction r = p - centre
// read correctly. (Viewed as an Image, top row first, a face therefore shows t growing
// downwards, which is how the GL table below orients the faces; no flip is needed.)
//
// The GL spec's cube map face selection (OpenGL 4.5 core, section 8.13, table 8.19):
// the direction r = (rx, ry, rz) picks the face of its major axis ma (largest |r|
// component), then
//   face  major axis  sc    tc    ma
//   +X    +rx         -rz   -ry   rx
//   -X    -rx         +rz   -ry   rx
//   +Y    +ry         +rx   +rz   ry
//   -Y    -ry         +rx   -rz   ry
//   +Z    +rz         +rx   -ry   rz
//   -Z    -rz         -rx   -ry   rz
//   s = (sc / |ma| + 1) / 2,  t = (tc / |ma| + 1) / 2.
// Each face is rendered as a 90-degree perspective view from `centre` along its major
// axis with exactly this mapping, so texel (i, j) holds what is seen along the direction
// whose (s, t) is that texel's centre.
//
// Rasterisation: per face the 90-degree frustum (near plane kNearPlane world units; no
// far plane) clips every triangle in homogeneous space (near plane and the four sides,
// Sutherland-Hodgman; triangles wholly inside are not touched); vertices snap to 1/256
// pixel; edge functions are exact integers with a top-left fill rule (a pixel centre on
// an edge shared by two triangles is drawn once); the depth buffer holds 1/w (w: the
// distance along the face's major axis) and keeps the first triangle on ties. Objects
// whose bounding sphere is outside a face's frustum are skipped for that face.
//
// Threads: settings.threads threads (the calling thread plus threads - 1 workers started
// by the constructor) share each render: vertex transform and lighting by object, triangle
// setup by face, rasterisation by (face, band of rows). Every texel is written by one
// work item in a fixed triangle order, so the bytes are identical for any thread count.
// Memory: the constructor allocates the depth buffer and the room; per-scene buffers
// (transformed vertices, per-face triangle lists) grow on the first render and only when
// a later scene is larger, so rendering the same scene again allocates nothing.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include <glm/vec3.hpp>

#include "frameplan/render/mesh.h"
#include "frameplan/render/scene_script.h"

namespace frameplan::render {

struct CpuCubeSettings {
  int face_size = 128;  // texels per face edge, in [1, 4096]
  int threads = 2;      // in [1, 64]
  // Throws std::invalid_argument naming the field and its allowed range.
  void validate() const;
};

struct CpuCubeStats {
  // Of the last render: triangles set up (projected, edge functions and bounds made),
  // summed over the six faces: those that survive per-face object culling and are not
  // wholly outside the face's frustum (a clipped triangle counts as the triangles its
  // clipped polygon was fanned into). Includes those too small to cover a texel centre.
  std::int64_t triangles = 0;
  // Texels that passed the depth test (written), summed over the six faces.
  std::int64_t fragments = 0;
};

struct CpuCubeScene {
  const Mesh* mesh = nullptr;  // may be null when objects is empty
  std::span<const ObjectInstance> objects;
  float room_size = 100;
  std::span<const PointLight> lights;
  glm::vec3 ambient{0.1f};
};

// Implementation types of CpuCubeRenderer (its per-face scratch), not an API.
namespace cpu_cube_detail {
struct ClipVertex {
  float x, y, w;  // homogeneous: inside when w >= near, |x| <= w, |y| <= w
  glm::vec3 color;
};
struct ProjectedVertex {
  std::int32_t x = 0, y = 0;  // 1/256 texel fixed point
  float inv_w = 0;
  glm::vec3 color_over_w{0.0f};
};
struct FaceVertex {
  ClipVertex clip;
  std::uint8_t outside;  // bit p: outside clip plane p
  ProjectedVertex projected;  // when outside == 0
};
}  // namespace cpu_cube_detail

class CpuCubeRenderer {
 public:
  static constexpr float kNearPlane = 0.01f;
  static constexpr int kRoomWallSubdivisions = 16;
  static constexpr glm::vec3 kRoomAlbedo{0.80f, 0.78f, 0.74f};

  // Throws std::invalid_argument when settings.validate() does.
  explicit CpuCubeRenderer(const CpuCubeSettings& settings);
  ~CpuCubeRenderer();
  CpuCubeRenderer(const CpuCubeRenderer&) = delete;
  CpuCubeRenderer& operator=(const CpuCubeRenderer&) = delete;

  const CpuCubeSettings& settings() const { return settings_; }
  // Bytes render() writes: 6 * face_size * face_size * 4.
  std::size_t output_bytes() const;

  // Renders the six faces seen from `centre` into rgba_out (layout above). Throws
  // std::invalid_argument when rgba_out.size() != output_bytes(), when objects are given
  // without a mesh, or when room_size is not positive.
  void render(const CpuCubeScene& scene, glm::vec3 centre, std::span<std::uint8_t> rgba_out);

  CpuCubeStats stats() const { return stats_; }

 private:
  // A triangle of one face after clipping: vertices in 1/256 texel fixed point, 1/w and
  // color / w per vertex, and its texel bounding box (inclusive).
  struct ScreenTriangle {
    std::int32_t x[3];
    std::int32_t y[3];
    float inv_w[3];
    glm::vec3 color_over_w[3];
    std::int32_t col_min, col_max, row_min, row_max;
  };
  using ClipVertex = cpu_cube_detail::ClipVertex;
  using ProjectedVertex = cpu_cube_detail::ProjectedVertex;
  using FaceVertex = cpu_cube_detail::FaceVertex;
  struct WorldVertex {
    glm::vec3 position;
    glm::vec3 color;  // lit, unclamped
  };
  struct ObjectSphere {
    glm::vec3 centre;
    float radius;
  };

  using WorkFn = void (*)(void* context, int item);
  // Runs fn(context, 0 .. items - 1) on the calling thread and the workers; returns when
  // all are done.
  void run_parallel(int items, WorkFn fn, void* context);
  void worker_loop();
  void light_vertices(const CpuCubeScene& scene, glm::vec3 centre, int item);
  void setup_face(const CpuCubeScene& scene, glm::vec3 centre, int face);
  void raster_band(int face, int band, std::span<std::uint8_t> rgba_out);

  CpuCubeSettings settings_;
  CpuCubeStats stats_;
  int bands_ = 1;
  int rows_per_band_ = 1;

  Mesh room_unit_;  // the room for room_size 1
  std::vector<float> depth_;  // 6 * n * n, 1/w
  std::vector<WorldVertex> vertices_;  // room first, then object k at vertex_base_[k]
  std::vector<std::size_t> vertex_base_;
  std::vector<ObjectSphere> spheres_;
  std::vector<std::vector<ScreenTriangle>> face_triangles_;  // per face, covering a texel
  std::array<std::int64_t, 6> face_setup_triangles_{};
  std::array<std::vector<FaceVertex>, 6> face_scratch_;  // per face, one mesh's vertices
  std::vector<std::int64_t> item_fragments_;  // per raster item

  // Worker pool.
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  WorkFn work_fn_ = nullptr;
  void* work_context_ = nullptr;
  int work_items_ = 0;
  int next_item_ = 0;
  int items_done_ = 0;
  std::uint64_t generation_ = 0;
  bool stopping_ = false;
};

}  // namespace frameplan::render
