// thakur: Thakur, Cheng & Miura 2003. The light-centred angular table (ridge-edge loops
// rasterised into angular spans; shadows/angular_table.h, which documents the
// discretisation and its error) is built on the CPU per light, each cube face cropped to
// the casters in it as the shadow maps are (distance_map.h fit_face_rects), and uploaded
// as the kDistanceMap mark, so the lit pass is a lookup only: no ray or shadow-polygon
// test per pixel.
//
// Its limit: shadow edges are placed to within half a table cell, and a cell keeps the
// far end of the spans covering it, so a receiver nearer the light than that far end
// (a caster's own contact shadow, a caster close behind another within one cell) is lit.
#include <array>
#include <memory>
#include <vector>

#include "distance_map.h"
#include "frameplan/render/shadows/angular_table.h"
#include "gl_util.h"
#include "techniques.h"

namespace frameplan::render::shadows {
namespace {

class Thakur final : public ShadowTechnique {
 public:
  explicit Thakur(const ShadowSettings& s) : settings_(s), size_(s.thakur_table_size) {}
  ~Thakur() override {
    if (gl_ != nullptr && texture_ != 0) gl_->DeleteTextures(1, &texture_);
  }
  std::string_view variant_id() const override { return "thakur"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    gl_ = setup.gl;
    const gl::Functions& gl = *gl_;
    texture_ = make_distance_array_texture(gl, size_);
    if (setup.geometry.mesh != nullptr && setup.geometry.adjacency != nullptr) {
      table_ = std::make_unique<AngularTable>(*setup.geometry.mesh, *setup.geometry.adjacency, size_);
      spheres_ = caster_spheres(setup.geometry);
    } else {
      empty_.assign(static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_), AngularTable::kEmpty);
    }
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    // The table fitted to the casters: each cube face cropped to the part they fall in,
    // the lookup's views cropped alike.
    const std::array<FaceRect, 6> rects =
        fit_face_rects(light, spheres_, size_, settings_.fit_maps);
    if (table_) {
      for (int face = 0; face < 6; ++face) {
        const FaceRect& r = rects[static_cast<std::size_t>(face)];
        table_->set_face_crop(face, r.x0, r.x1, r.y0, r.y1);
      }
      table_->clear();
      for (const ObjectInstance& object : setup_.geometry.objects) {
        counters_.silhouette_edges += table_->add_caster(object.world_from_object, light);
      }
      counters_.shadow_volume_triangles += table_->spans();
    }
    const gl::Functions& gl = *gl_;
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, texture_);
    // Each face to the layer of its index; a face no caster reaches is never looked up.
    for (int face = 0; face < 6; ++face) {
      if (rects[static_cast<std::size_t>(face)].empty()) continue;
      const float* cells = table_ ? table_->face(face).data() : empty_.data();
      gl.TexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, face, size_, size_, 1, GL_RED, GL_FLOAT, cells);
    }
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
    gl.Viewport(0, 0, setup_.width, setup_.height);
    views_ = cube_face_views(light, rects, kDistanceNearPlane, distance_far_plane(setup_.room_size),
                             /*layer_per_face=*/true);
    views_.texture = texture_;
    return {ShadowMarkKind::kDistanceMap, &views_, settings_.bias};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  int size_ = 0;
  ShadowSetup setup_;
  const gl::Functions* gl_ = nullptr;
  GLuint texture_ = 0;
  DistanceViews views_;
  std::vector<glm::vec4> spheres_;
  std::unique_ptr<AngularTable> table_;
  std::vector<float> empty_;  // no caster geometry: every cell empty
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_thakur(const ShadowSettings& settings) {
  return std::make_unique<Thakur>(settings);
}

}  // namespace frameplan::render::shadows
