// mccool: shadow-volume reconstruction from depth maps (McCool 2000; CLAIMS.md SH, C5).
// Per light and frame a distance map is rendered from the light (fitted to the casters
// as shadow_map's is: one view, or the cube faces they reach, each cropped to them;
// distance_map.h) and read back; edge detection on each view (depth_edges.h) counts the
// depth map's edges. The volume is rebuilt from the map's texels: the texels holding a
// caster are capped across their whole footprints by one surface through their corners
// (each corner at the farthest of its texels' distances, pushed `bias` past the surface),
// walls to infinity rise along the edges between them and the texels holding none (the
// depth map's edges against the background: the casters' silhouettes seen from the
// light), and a dark cap closes the volume at infinity. Each view's volume is closed on
// its own, so the views' seams leave no gap; the volumes are counted with depth-fail
// stencil.
//
// Its limit: the rebuilt volume is the map's own shadow test turned into geometry, so its
// shadow edges are placed to a map texel (ShadowSettings::mccool_map_size per view) as
// that texel lands on the receiver; a steep or distant receiver stretches one texel over
// many pixels. Where one caster stands in front of another the cap bridges the two within
// a texel, so a receiver between them there may be shadowed a texel early. Its cost grows
// with the texels the casters cover: fitting the views to the casters buys accuracy with
// volume geometry.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "distance_map.h"
#include "frameplan/render/shadows/depth_edges.h"
#include "shadow_volume.h"
#include "techniques.h"

namespace frameplan::render {

std::int64_t detect_depth_edges(std::span<const float> face, int size, float slope_texels,
                                std::vector<std::uint8_t>& cells) {
  const int n = size - 1;
  cells.assign(static_cast<std::size_t>(n) * n, 0);
  const float footprint = 2.0f / static_cast<float>(size);  // a texel's angle, about
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const float d[4] = {face[static_cast<std::size_t>(j) * size + i],
                          face[static_cast<std::size_t>(j) * size + i + 1],
                          face[static_cast<std::size_t>(j + 1) * size + i],
                          face[static_cast<std::size_t>(j + 1) * size + i + 1]};
      const float lo = std::min(std::min(d[0], d[1]), std::min(d[2], d[3]));
      const float hi = std::max(std::max(d[0], d[1]), std::max(d[2], d[3]));
      if (hi >= kNoOccluder) continue;
      if (hi - lo < slope_texels * footprint * lo) cells[static_cast<std::size_t>(j) * n + i] = 1;
    }
  }
  std::int64_t edges = 0;
  auto cell = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < n && j < n && cells[static_cast<std::size_t>(j) * n + i] != 0;
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (!cell(i, j)) continue;
      edges += (cell(i - 1, j) ? 0 : 1) + (cell(i + 1, j) ? 0 : 1) + (cell(i, j - 1) ? 0 : 1) +
               (cell(i, j + 1) ? 0 : 1);
    }
  }
  return edges;
}

namespace shadows {
namespace {

class McCool final : public ShadowTechnique {
 public:
  explicit McCool(const ShadowSettings& s) : settings_(s) {}
  std::string_view variant_id() const override { return "mccool"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    size_ = settings_.mccool_map_size;
    map_.setup(setup, size_, settings_.slope_bias, settings_.fit_maps);
    texels_.resize(static_cast<std::size_t>(size_) * size_);
    corners_.resize(static_cast<std::size_t>(size_ + 1) * (size_ + 1));
    corner_r_.resize(corners_.size());
    // Per texel at most: 2 cap and 2 dark cap triangles, 4 walls of 2.
    max_vertices_ = 6 * static_cast<std::size_t>(size_) * size_ * (12 + 24);
    vertices_.reserve(max_vertices_);
    rasterizer_.setup(*setup.gl, max_vertices_);
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *setup_.gl;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    if (setup_.geometry.objects.empty()) return {ShadowMarkKind::kStencil, nullptr, 0};
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    const int draws = map_.render(light);
    counters_.draw_calls += draws;
    counters_.triangles += draws * setup_.geometry.mesh->triangle_count() *
                           static_cast<std::int64_t>(setup_.geometry.objects.size());
    vertices_.clear();
    const DistanceViews& views = map_.views();
    const int n = size_;
    for (int layer = 0; layer < views.layers; ++layer) {
      map_.read_layer(layer, texels_.data());
      counters_.silhouette_edges +=
          detect_depth_edges(texels_, size_, settings_.mccool_edge_slope, cells_);
      // The directions from the light through the view's texel corners.
      const glm::dmat4 world_from_clip = glm::inverse(glm::dmat4(views.view_proj[layer]));
      for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
          const glm::dvec4 p = world_from_clip * glm::dvec4(-1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n, 0.0, 1.0);
          corners_[static_cast<std::size_t>(j) * (n + 1) + i] =
              glm::vec3(glm::normalize(glm::dvec3(p) / p.w - glm::dvec3(light)));
        }
      }
      auto distance = [&](int i, int j) {
        if (i < 0 || j < 0 || i >= n || j >= n) return kNoOccluder;
        return texels_[static_cast<std::size_t>(j) * n + i];
      };
      // Each corner's distance: the farthest of the casters in the texels around it, so
      // the cap is one surface over the occupied texels (no cracks between them) and
      // never in front of a caster it covers.
      for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
          float r = 0.0f;
          for (int dj = -1; dj <= 0; ++dj) {
            for (int di = -1; di <= 0; ++di) {
              const float d = distance(i + di, j + dj);
              if (d < kNoOccluder) r = std::max(r, d);
            }
          }
          corner_r_[static_cast<std::size_t>(j) * (n + 1) + i] = r + settings_.bias;
        }
      }
      auto at = [&](int i, int j) {
        const std::size_t k = static_cast<std::size_t>(j) * (n + 1) + i;
        return glm::vec4(light + corners_[k] * corner_r_[k], 1.0f);
      };
      auto far = [&](int i, int j) {
        return glm::vec4(corners_[static_cast<std::size_t>(j) * (n + 1) + i], 0.0f);
      };
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          if (distance(i, j) >= kNoOccluder) continue;
          // The footprint's loop of corners (i, j) -> (i+1, j) -> (i+1, j+1) -> (i, j+1),
          // turned to run counter-clockwise seen from the light (the cap faces the light,
          // outward of the volume), and the texel across each loop edge.
          int loop[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          int across[4][2] = {{i, j - 1}, {i + 1, j}, {i, j + 1}, {i - 1, j}};
          const glm::vec3 d0 = corners_[static_cast<std::size_t>(j) * (n + 1) + i];
          const glm::vec3 d1 = corners_[static_cast<std::size_t>(j) * (n + 1) + i + 1];
          const glm::vec3 d2 = corners_[static_cast<std::size_t>(j + 1) * (n + 1) + i + 1];
          if (glm::dot(glm::cross(d1 - d0, d2 - d0), d0) > 0.0f) {
            std::swap(loop[1][0], loop[3][0]);
            std::swap(loop[1][1], loop[3][1]);
            const int flipped[4][2] = {{i - 1, j}, {i, j + 1}, {i + 1, j}, {i, j - 1}};
            std::copy(&flipped[0][0], &flipped[0][0] + 8, &across[0][0]);
          }
          for (int t = 0; t < 2; ++t) {
            const int* a = loop[0];
            const int* b = loop[1 + t];
            const int* c = loop[2 + t];
            vertices_.insert(vertices_.end(), {at(a[0], a[1]), at(b[0], b[1]), at(c[0], c[1]),
                                               far(a[0], a[1]), far(c[0], c[1]), far(b[0], b[1])});
          }
          // A wall to infinity along each edge against the background (the depth map's
          // edges: the casters' silhouettes seen from the light, and the view's border).
          for (int e = 0; e < 4; ++e) {
            if (distance(across[e][0], across[e][1]) < kNoOccluder) continue;
            const int* a = loop[e];
            const int* b = loop[(e + 1) % 4];
            vertices_.insert(vertices_.end(), {at(b[0], b[1]), at(a[0], a[1]), far(a[0], a[1]),
                                               at(b[0], b[1]), far(a[0], a[1]), far(b[0], b[1])});
          }
        }
      }
    }
    rasterizer_.count_depth_fail(vertices_, max_vertices_, counters_);
    return {ShadowMarkKind::kStencil, nullptr, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  ShadowSetup setup_;
  int size_ = 64;
  DistanceMap map_;
  VolumeRasterizer rasterizer_;
  std::vector<float> texels_;
  std::vector<glm::vec3> corners_;
  std::vector<float> corner_r_;
  std::vector<std::uint8_t> cells_;
  std::vector<glm::vec4> vertices_;
  std::size_t max_vertices_ = 0;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_mccool(const ShadowSettings& settings) {
  return std::make_unique<McCool>(settings);
}

}  // namespace shadows
}  // namespace frameplan::render
