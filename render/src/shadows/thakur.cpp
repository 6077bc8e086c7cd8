// thakur: Thakur, Cheng & Miura 2003. The light-centred angular table (ridge-edge loops
// rasterised into angular spans; shadows/angular_table.h, which documents the
// discretisation and its error) is built on the CPU per light and uploaded as the
// kCubeDistance mark, so the lit pass is a lookup only: no ray or shadow-polygon test per
// pixel.
#include <memory>
#include <vector>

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
    texture_ = make_distance_cube_texture(gl, size_);
    if (setup.geometry.mesh != nullptr && setup.geometry.adjacency != nullptr) {
      table_ = std::make_unique<AngularTable>(*setup.geometry.mesh, *setup.geometry.adjacency, size_);
    } else {
      empty_.assign(static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_), AngularTable::kEmpty);
    }
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    if (table_) {
      table_->clear();
      for (const ObjectInstance& object : setup_.geometry.objects) {
        counters_.silhouette_edges += table_->add_caster(object.world_from_object, light);
      }
      counters_.shadow_volume_triangles += table_->spans();
    }
    const gl::Functions& gl = *gl_;
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, texture_);
    for (int face = 0; face < 6; ++face) {
      const float* cells = table_ ? table_->face(face).data() : empty_.data();
      gl.TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(face), 0, 0, 0, size_,
                       size_, GL_RED, GL_FLOAT, cells);
    }
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
    gl.Viewport(0, 0, setup_.width, setup_.height);
    return {ShadowMarkKind::kCubeDistance, texture_, settings_.bias};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  int size_ = 0;
  ShadowSetup setup_;
  const gl::Functions* gl_ = nullptr;
  GLuint texture_ = 0;
  std::unique_ptr<AngularTable> table_;
  std::vector<float> empty_;  // no caster geometry: every cell empty
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_thakur(const ShadowSettings& settings) {
  return std::make_unique<Thakur>(settings);
}

}  // namespace frameplan::render::shadows
