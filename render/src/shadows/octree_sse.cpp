// octree_sse: Rautenbach et al 2008 (CLAIMS.md SH, C1, C2, T4.2): shadow volumes
// precomputed per static light (SSE2 silhouettes, finite extrusion past the room so every
// triangle has bounds) and kept in an octree; per frame only the nodes inside the view
// frustum's side planes are drawn, with depth-fail counting. The static volumes and their
// octrees are built once, on the first frame that sees the light (the one-off
// construction cost C2 names), and again only if a static light moves. A dynamic light's
// volume and octree are rebuilt every frame (the cost C2 says makes it comparable to plain
// stencil volumes).
//
// Its limit: as depth_fail's (exact up to edge coverage), with the finite extrusion past
// the room: a receiver beyond the room's extent would fall outside the volume, and there
// is none in this renderer's scenes.
#include <memory>
#include <utility>
#include <vector>

#include "frameplan/render/shadows/octree.h"
#include "shadow_volume.h"
#include "techniques.h"

namespace frameplan::render::shadows {
namespace {

class OctreeSse final : public ShadowTechnique {
 public:
  explicit OctreeSse(const ShadowSettings& s) : settings_(s) {}
  std::string_view variant_id() const override { return "octree_sse"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    builder_.setup(setup.geometry);
    kernel_ = settings_.sse2 ? SilhouetteKernel::kSse2 : SilhouetteKernel::kScalar;
    // Past the far side of the room from any caster vertex.
    extrude_ = 1.8f * setup.room_size;
    scratch_.reserve(builder_.max_vertices());
    sorted_.reserve(builder_.max_vertices());
    lights_.resize(static_cast<std::size_t>(setup.light_count));
    ranges_.reserve(1024);
    rasterizer_.setup(*setup.gl, builder_.max_vertices());
    capacity_ = builder_.max_vertices();
  }

  void prepare_frame(const ShadowFrame& frame) override {
    counters_ = {};
    planes_ = frustum_side_planes(frame.camera->projection * frame.camera->view);
    if (builder_.instance_count() == 0) return;
    // (Re)build static lights whose volume is missing or stale, then lay the GPU buffer
    // out as [static volumes ... | dynamic scratch].
    bool relayout = false;
    for (std::size_t i = 0; i < frame.lights.size() && i < lights_.size(); ++i) {
      const PointLight& l = frame.lights[i];
      LightVolume& v = lights_[i];
      if (l.dynamic || (v.built && v.position == l.position)) continue;
      scratch_.clear();
      v.silhouette_edges = builder_.build(l.position, kernel_, extrude_, scratch_);
      v.octree.build(scratch_, settings_.octree_leaf_triangles, settings_.octree_max_depth, v.vertices);
      v.position = l.position;
      v.built = true;
      relayout = true;
    }
    if (relayout) {
      std::size_t offset = 0;
      for (LightVolume& v : lights_) {
        v.offset = offset;
        if (v.built) offset += v.vertices.size();
      }
      dynamic_offset_ = offset;
      const std::size_t needed = offset + builder_.max_vertices();
      if (needed > capacity_) {
        rasterizer_.setup(*setup_.gl, needed);  // re-specifies the buffer's storage
        capacity_ = needed;
      }
      for (const LightVolume& v : lights_) {
        if (v.built) rasterizer_.upload(v.vertices, v.offset);
      }
    }
  }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *setup_.gl;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    if (builder_.instance_count() == 0) return {ShadowMarkKind::kStencil, 0, 0};
    const PointLight& light = frame.lights[static_cast<std::size_t>(light_index)];
    LightVolume& v = lights_[static_cast<std::size_t>(light_index)];
    const TriangleOctree* octree = &v.octree;
    std::size_t base = v.offset;
    if (light.dynamic) {
      scratch_.clear();
      counters_.silhouette_edges += builder_.build(light.position, kernel_, extrude_, scratch_);
      dynamic_octree_.build(scratch_, settings_.octree_leaf_triangles, settings_.octree_max_depth,
                            sorted_);
      rasterizer_.upload(sorted_, dynamic_offset_);
      octree = &dynamic_octree_;
      base = dynamic_offset_;
    } else {
      counters_.silhouette_edges += v.silhouette_edges;
    }
    ranges_.clear();
    octree->query(planes_, ranges_);
    rasterizer_.begin_depth_fail();
    for (const auto& [first, count] : ranges_) {
      rasterizer_.draw(base + first, count);
      counters_.draw_calls += 1;
      counters_.triangles += count / 3;
      counters_.shadow_volume_triangles += count / 3;
    }
    rasterizer_.end();
    return {ShadowMarkKind::kStencil, 0, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  struct LightVolume {
    bool built = false;
    glm::vec3 position{0.0f};
    TriangleOctree octree;
    std::vector<glm::vec4> vertices;  // sorted by the octree
    std::size_t offset = 0;           // in the GPU buffer, vertices
    std::int64_t silhouette_edges = 0;
  };
  ShadowSettings settings_;
  ShadowSetup setup_;
  SilhouetteKernel kernel_ = SilhouetteKernel::kSse2;
  VolumeBuilder builder_;
  VolumeRasterizer rasterizer_;
  float extrude_ = 180.0f;
  std::vector<LightVolume> lights_;
  TriangleOctree dynamic_octree_;
  std::vector<glm::vec4> scratch_, sorted_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges_;
  std::array<glm::vec4, 4> planes_{};
  std::size_t dynamic_offset_ = 0;
  std::size_t capacity_ = 0;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_octree_sse(const ShadowSettings& settings) {
  return std::make_unique<OctreeSse>(settings);
}

}  // namespace frameplan::render::shadows
