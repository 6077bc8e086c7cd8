// thakur: Thakur, Cheng & Miura 2003. Per light, the ridge (silhouette) edges of every
// caster are found on the CPU from the edge adjacency (silhouette.cpp); the faces they
// enclose (the lit faces, bounded by the ridge-edge loops: the inexact silhouette) are
// projected onto a light-centred angular table and rasterised into it, each cell keeping
// the nearest caster distance of the spans that cover it. The table is six cube faces of
// ShadowSettings::thakur_table_size cells (angular cells of about 90/size degrees at a
// face centre), uploaded as the kCubeDistance mark, so the lit pass is a lookup only: no
// ray or shadow-polygon test per pixel.
//
// Discretisation and its error: a cell is covered when its centre lies inside a
// projected span, so shadow edges are placed to within half a cell (up to about
// 0.35 x 90/size degrees, seen from the light). A covered cell stores, per span, the
// largest distance of the span's three corners (the span's far end), so the caster's own
// lit side is never self-shadowed; a receiver closer to the caster than that (contact
// shadows within one face's depth extent) is lit. A span is drawn on a cube face only when
// all its corners lie in front of the light on that face's axis; casters closer to the
// light than their own size may therefore lose spans across face seams.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "frameplan/render/shadows/silhouette.h"
#include "gl_util.h"
#include "techniques.h"

namespace frameplan::render::shadows {
namespace {

constexpr float kFar = 1.0e30f;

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
    gl.GenTextures(1, &texture_);
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, texture_);
    gl.TexStorage2D(GL_TEXTURE_CUBE_MAP, 1, GL_R32F, size_, size_);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    const std::size_t cells = static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_);
    for (auto& face : table_) face.assign(cells, kFar);
    const Mesh* mesh = setup.geometry.mesh;
    if (mesh != nullptr && setup.geometry.adjacency != nullptr) {
      planes_ = make_face_planes(mesh->positions, mesh->triangles);
      edges_ = make_silhouette_edges(*mesh, *setup.geometry.adjacency);
      two_sided_ = !setup.geometry.adjacency->closed_and_oriented();
      world_.resize(mesh->positions.size());
      silhouette_.reserve(setup.geometry.adjacency->edges.size());
      lit_.reserve(planes_.nx.size());
    }
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    for (auto& face : table_) std::fill(face.begin(), face.end(), kFar);
    const Mesh* mesh = setup_.geometry.mesh;
    if (mesh != nullptr && setup_.geometry.adjacency != nullptr) {
      for (const ObjectInstance& object : setup_.geometry.objects) build_object(*mesh, object, light);
    }
    const gl::Functions& gl = *gl_;
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, texture_);
    for (int face = 0; face < 6; ++face) {
      gl.TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(face), 0, 0, 0, size_,
                       size_, GL_RED, GL_FLOAT, table_[static_cast<std::size_t>(face)].data());
    }
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
    gl.Viewport(0, 0, setup_.width, setup_.height);
    return {ShadowMarkKind::kCubeDistance, texture_, settings_.bias};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  void build_object(const Mesh& mesh, const ObjectInstance& object, glm::vec3 light) {
    const glm::vec3 local = glm::vec3(glm::inverse(object.world_from_object) * glm::vec4(light, 1.0f));
    counters_.silhouette_edges += static_cast<std::int64_t>(extract_silhouette(
        SilhouetteKernel::kScalar, planes_, edges_, local, two_sided_, lit_, silhouette_));
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      world_[v] = glm::vec3(object.world_from_object * glm::vec4(mesh.positions[v], 1.0f)) - light;
    }
    // The spans inside the ridge-edge loops: the lit faces (every face in two-sided mode,
    // where an unlit face casts from its other side).
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
      if (!two_sided_ && lit_[f] == 0) continue;
      const auto& t = mesh.triangles[f];
      const glm::vec3 a = world_[t[0]], b = world_[t[1]], c = world_[t[2]];
      const float far = std::max({glm::length(a), glm::length(b), glm::length(c)});
      for (int face = 0; face < 6; ++face) rasterise(face, a, b, c, far);
      ++counters_.shadow_volume_triangles;
    }
  }

  // GL cube map face coordinates: (major axis value, s, t) for direction d.
  static void face_coords(int face, glm::vec3 d, float& ma, float& sc, float& tc) {
    switch (face) {
      case 0: ma = d.x; sc = -d.z; tc = -d.y; break;
      case 1: ma = -d.x; sc = d.z; tc = -d.y; break;
      case 2: ma = d.y; sc = d.x; tc = d.z; break;
      case 3: ma = -d.y; sc = d.x; tc = -d.z; break;
      case 4: ma = d.z; sc = d.x; tc = -d.y; break;
      default: ma = -d.z; sc = -d.x; tc = -d.y; break;
    }
  }

  void rasterise(int face, glm::vec3 a, glm::vec3 b, glm::vec3 c, float far) {
    float px[3], py[3];
    const glm::vec3 p[3] = {a, b, c};
    const float n = static_cast<float>(size_);
    for (int k = 0; k < 3; ++k) {
      float ma = 0, sc = 0, tc = 0;
      face_coords(face, p[k], ma, sc, tc);
      if (!(ma > 1.0e-4f)) return;
      px[k] = (sc / ma * 0.5f + 0.5f) * n;
      py[k] = (tc / ma * 0.5f + 0.5f) * n;
    }
    const float area = (px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]);
    if (area == 0.0f) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({px[0], px[1], px[2]}))));
    const int x1 = std::min(size_ - 1, static_cast<int>(std::ceil(std::max({px[0], px[1], px[2]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({py[0], py[1], py[2]}))));
    const int y1 = std::min(size_ - 1, static_cast<int>(std::ceil(std::max({py[0], py[1], py[2]}))));
    if (x0 > x1 || y0 > y1) return;
    const float sign = area > 0.0f ? 1.0f : -1.0f;
    std::vector<float>& cells = table_[static_cast<std::size_t>(face)];
    for (int y = y0; y <= y1; ++y) {
      const float cy = static_cast<float>(y) + 0.5f;
      for (int x = x0; x <= x1; ++x) {
        const float cx = static_cast<float>(x) + 0.5f;
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const int j = (k + 1) % 3;
          const float e = (px[j] - px[k]) * (cy - py[k]) - (py[j] - py[k]) * (cx - px[k]);
          inside = sign * e >= 0.0f;
        }
        if (!inside) continue;
        float& cell = cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(size_) +
                            static_cast<std::size_t>(x)];
        cell = std::min(cell, far);
      }
    }
  }

  ShadowSettings settings_;
  int size_ = 0;
  ShadowSetup setup_;
  const gl::Functions* gl_ = nullptr;
  GLuint texture_ = 0;
  std::vector<float> table_[6];
  FacePlanes planes_;
  SilhouetteEdges edges_;
  bool two_sided_ = false;
  std::vector<glm::vec3> world_;
  std::vector<std::uint8_t> lit_;
  std::vector<SilhouetteEdge> silhouette_;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_thakur(const ShadowSettings& settings) {
  return std::make_unique<Thakur>(settings);
}

}  // namespace frameplan::render::shadows
