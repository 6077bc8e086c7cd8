// ShadowTechnique: the hook where a shadow algorithm marks, per light, what that light
// does not reach, between the depth/ambient pass and the light's additive pass.
//
// The frame (renderer.h) runs:
//   1. clear; depth/ambient pass (depth written, LESS)
//   2. technique->prepare_frame(frame)                     -- once per frame
//   3. for each light i:
//        mark = technique->mark_shadow(i, frame)            -- the per-light shadow step
//        light i's additive pass (blend ONE,ONE; depth EQUAL; no depth writes), lit only
//        where `mark` says
//   4. technique->counters() is added to the frame's counters.
// Without a technique (shadows not called for, or `none`) lights just add.
//
// Contract for implementations (render/shadows/, one file per variant, named by the
// catalog's shadow variant id, e.g. "depth_fail"):
// - setup() is called once, with the context current, after the renderer built its
//   buffers: create GL objects there, never in prepare_frame or mark_shadow (no
//   allocation in the frame loop).
// - On entry to mark_shadow the renderer's FBO is bound, holding the colour and the
//   depth of the ambient pass; depth test on (LESS), depth writes off, blending off,
//   stencil test off, back faces culled, the viewport the full target. The technique
//   may change any GL state (program, VAO, masks, stencil, depth function, culling,
//   polygon offset, textures) and may render into its own FBOs; it must rebind the
//   renderer's FBO (ShadowSetup::target_framebuffer) and restore the full viewport
//   before returning. The renderer sets all the state its lit pass needs afterwards.
// - kStencil: the lit pass draws where stencil == 0 (shadowed pixels hold non-zero).
//   The technique clears the stencil itself when it needs to (the renderer clears it
//   once per frame, to 0, with colour and depth).
// - kDistanceMap: `views` is the light's distance map (DistanceViews below): per direction
//   from the light, the distance in world units to the nearest caster; the lit pass binds
//   its texture to kShadowTextureUnit and treats a fragment farther than stored + `bias`
//   as shadowed (and one whose direction no view covers as lit).
// - counters() returns the work done since the last prepare_frame (reset there).
// - The technique's GL objects belong to the platform's context: destroy the technique
//   before the Platform, with the context current (Platform::make_current).
// - No exceptions from prepare_frame or mark_shadow (docs/design.md decision 9); setup may
//   throw std::runtime_error.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/scene_script.h"

namespace frameplan::render {

namespace gl {
struct Functions;
}

inline constexpr int kShadowTextureUnit = 1;

// The renderer's geometry, for techniques that draw casters themselves.
struct ShadowGeometry {
  const Mesh* mesh = nullptr;                 // object space, already scaled as drawn
  const EdgeAdjacency* adjacency = nullptr;   // of `mesh`
  std::span<const ObjectInstance> objects;    // casters: every instance of `mesh`
  // GL names (GLuint), valid for the renderer's lifetime. The mesh VAO has position at
  // attribute 0, normal at 1, world_from_object as attributes 2..5 (divisor 1) and
  // albedo at 6 (divisor 1); draw with glDrawElementsInstanced(GL_TRIANGLES,
  // mesh_index_count, GL_UNSIGNED_INT, 0, objects.size()).
  std::uint32_t mesh_vao = 0;
  std::int32_t mesh_index_count = 0;
  std::uint32_t room_vao = 0;                 // same layout, one instance; not a caster
  std::int32_t room_index_count = 0;
  std::uint32_t frame_ubo = 0;                // binding 0: mat4 view_proj; vec4 eye
};

struct ShadowSetup {
  const gl::Functions* gl = nullptr;
  ShadowGeometry geometry;
  std::uint32_t target_framebuffer = 0;
  int width = 0;
  int height = 0;
  int light_count = 0;
  float room_size = 100.0f;
};

struct ShadowFrame {
  std::int64_t frame = 0;
  const CameraState* camera = nullptr;
  std::span<const PointLight> lights;  // at this frame
};

enum class ShadowMarkKind { kNone, kStencil, kDistanceMap };

// A light's distance map as up to six square perspective views from the light, each a
// layer of one R32F GL_TEXTURE_2D_ARRAY holding the distance (world units) to the nearest
// caster, 1e30 or more where none is. Either one view holds every caster (`single`: any
// direction is looked up in layer 0), or the views are cube faces: a direction belongs to
// the face of its major axis (+X, -X, +Y, -Y, +Z, -Z), whose layer is face_layer[face]
// (-1: no caster that way). A face's view may cover only part of the face (the part its
// casters fall in); a direction outside its view holds no caster.
struct DistanceViews {
  std::uint32_t texture = 0;
  int layers = 0;                 // views in use
  bool single = false;
  int face_layer[6] = {-1, -1, -1, -1, -1, -1};
  glm::mat4 view_proj[6]{};       // clip from world, per layer
};

struct ShadowMark {
  ShadowMarkKind kind = ShadowMarkKind::kNone;  // kNone: the light reaches everything
  const DistanceViews* views = nullptr;         // kDistanceMap only; valid until the next mark
  float bias = 0.05f;                           // kDistanceMap only, world units
};

struct ShadowCounters {
  std::int64_t draw_calls = 0;
  std::int64_t triangles = 0;                 // submitted by the technique
  std::int64_t silhouette_edges = 0;
  std::int64_t shadow_volume_triangles = 0;
};

class ShadowTechnique {
 public:
  virtual ~ShadowTechnique() = default;
  // The catalog's shadow variant id ("depth_fail", "shadow_map", ...).
  virtual std::string_view variant_id() const = 0;
  virtual void setup(const ShadowSetup& setup) = 0;
  virtual void prepare_frame(const ShadowFrame& frame) = 0;
  virtual ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) = 0;
  virtual ShadowCounters counters() const = 0;
};

}  // namespace frameplan::render
