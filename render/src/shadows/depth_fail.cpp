// depth_fail: stencil shadow volumes with depth-fail counting, the thesis's "Heidmann"
// baseline (CLAIMS.md SH; C1 compares octree_sse against it). Per light and frame the
// silhouette is found on the CPU from the edge adjacency (scalar kernel), the closed
// volume (light cap, sides, dark cap at infinity, w = 0) is uploaded and drawn once with
// two-sided stencil; depth clamp keeps the far plane from cutting it.
//
// Its limit: the volume is the casters' own silhouette, so it is exact up to the
// rasteriser's coverage at the shadow's edge; the light cap is the light-facing
// triangles, so a smooth mesh's terminator (triangles facing away whose interpolated
// normals face the light) is left to the lit pass, which does not light it. Its cost is
// the volumes' fill, which grows with the screen area they cover.
#include <vector>

#include "shadow_volume.h"
#include "techniques.h"

namespace frameplan::render::shadows {
namespace {

class DepthFail final : public ShadowTechnique {
 public:
  std::string_view variant_id() const override { return "depth_fail"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    builder_.setup(setup.geometry);
    vertices_.reserve(builder_.max_vertices());
    rasterizer_.setup(*setup.gl, builder_.max_vertices());
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *setup_.gl;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    if (builder_.instance_count() == 0) return {ShadowMarkKind::kStencil, 0, 0};
    vertices_.clear();
    counters_.silhouette_edges += builder_.build(
        frame.lights[static_cast<std::size_t>(light_index)].position, SilhouetteKernel::kScalar,
        0.0f, vertices_);
    rasterizer_.count_depth_fail(vertices_, vertices_.size(), counters_);
    return {ShadowMarkKind::kStencil, 0, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSetup setup_;
  VolumeBuilder builder_;
  VolumeRasterizer rasterizer_;
  std::vector<glm::vec4> vertices_;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_depth_fail(const ShadowSettings&) {
  return std::make_unique<DepthFail>();
}

}  // namespace frameplan::render::shadows
