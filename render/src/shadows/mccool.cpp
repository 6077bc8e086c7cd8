// mccool: shadow-volume reconstruction from depth maps (McCool 2000; CLAIMS.md SH, C5).
// Per light and frame: a cube depth (distance) map is rendered from the light and read
// back; edge detection on each face (depth_edges.h) finds the continuous occluder cells;
// the volume is rebuilt from them -- a cap of the cells' texel points pushed `bias` past
// the surface, side quads from the cells' boundary edges (the detected depth edges) and
// a dark cap at infinity -- and counted with depth-fail stencil. Its exactness is the
// depth map's: shadow edges sit within a texel of the true ones (a map of
// ShadowSettings::mccool_map_size, 64 by default), and the cube faces' seams leave a
// texel-wide gap.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include "cube_map.h"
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

// The direction of texel (s, t) in [0, 1]^2 of cube face `f` (the GL cube map layout).
glm::vec3 face_direction(int f, float s, float t) {
  const float u = 2.0f * s - 1.0f, v = 2.0f * t - 1.0f;
  switch (f) {
    case 0: return {1.0f, -v, -u};
    case 1: return {-1.0f, -v, u};
    case 2: return {u, 1.0f, v};
    case 3: return {u, -1.0f, -v};
    case 4: return {u, -v, 1.0f};
    default: return {-u, -v, -1.0f};
  }
}

class McCool final : public ShadowTechnique {
 public:
  explicit McCool(const ShadowSettings& s) : settings_(s) {}
  std::string_view variant_id() const override { return "mccool"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    size_ = settings_.mccool_map_size;
    map_.setup(setup, size_, settings_.slope_bias);
    texels_.resize(static_cast<std::size_t>(size_) * size_);
    points_.resize(texels_.size());
    // Per cell at most: 2 cap + 2 dark cap triangles, 4 side quads.
    max_vertices_ = 6 * static_cast<std::size_t>(size_ - 1) * (size_ - 1) * (12 + 24);
    vertices_.reserve(max_vertices_);
    rasterizer_.setup(*setup.gl, max_vertices_);
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *setup_.gl;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    if (setup_.geometry.objects.empty()) return {ShadowMarkKind::kStencil, 0, 0};
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    const int draws = map_.render(light);
    counters_.draw_calls += draws;
    counters_.triangles += draws * setup_.geometry.mesh->triangle_count() *
                           static_cast<std::int64_t>(setup_.geometry.objects.size());
    vertices_.clear();
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, map_.texture());
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    const int n = size_ - 1;
    for (int f = 0; f < 6; ++f) {
      gl.GetTexImage(GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(f), 0, GL_RED, GL_FLOAT,
                     texels_.data());
      counters_.silhouette_edges +=
          detect_depth_edges(texels_, size_, settings_.mccool_edge_slope, cells_);
      for (int j = 0; j < size_; ++j) {
        for (int i = 0; i < size_; ++i) {
          const std::size_t k = static_cast<std::size_t>(j) * size_ + i;
          if (texels_[k] >= kNoOccluder) continue;
          const glm::vec3 dir = glm::normalize(face_direction(
              f, (static_cast<float>(i) + 0.5f) / static_cast<float>(size_),
              (static_cast<float>(j) + 0.5f) / static_cast<float>(size_)));
          points_[k] = light + dir * (texels_[k] + settings_.bias);
        }
      }
      auto valid = [&](int i, int j) {
        return i >= 0 && j >= 0 && i < n && j < n && cells_[static_cast<std::size_t>(j) * n + i] != 0;
      };
      auto far = [&](const glm::vec3& p) { return glm::vec4(p - light, 0.0f); };
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          if (!valid(i, j)) continue;
          const glm::vec3 p00 = points_[static_cast<std::size_t>(j) * size_ + i];
          const glm::vec3 p10 = points_[static_cast<std::size_t>(j) * size_ + i + 1];
          const glm::vec3 p01 = points_[static_cast<std::size_t>(j + 1) * size_ + i];
          const glm::vec3 p11 = points_[static_cast<std::size_t>(j + 1) * size_ + i + 1];
          // The cell's loop p00 -> p10 -> p11 -> p01, turned to run counter-clockwise
          // seen from the light (the cap faces the light, outward of the volume).
          glm::vec3 loop[4] = {p00, p10, p11, p01};
          // Neighbour across loop edge e (from loop[e] to loop[e+1]).
          int across[4][2] = {{i, j - 1}, {i + 1, j}, {i, j + 1}, {i - 1, j}};
          const glm::vec3 normal = glm::cross(p10 - p00, p11 - p00) + glm::cross(p11 - p00, p01 - p00);
          if (glm::dot(normal, light - p00) < 0.0f) {
            std::swap(loop[1], loop[3]);
            // Edges now run p00->p01, p01->p11, p11->p10, p10->p00.
            int flipped[4][2] = {{i - 1, j}, {i, j + 1}, {i + 1, j}, {i, j - 1}};
            std::copy(&flipped[0][0], &flipped[0][0] + 8, &across[0][0]);
          }
          for (int t = 0; t < 2; ++t) {
            const glm::vec3 a = loop[0], b = loop[1 + t], c = loop[2 + t];
            vertices_.insert(vertices_.end(), {glm::vec4(a, 1), glm::vec4(b, 1), glm::vec4(c, 1),
                                               far(a), far(c), far(b)});
          }
          for (int e = 0; e < 4; ++e) {
            if (valid(across[e][0], across[e][1])) continue;
            const glm::vec3 a = loop[e], b = loop[(e + 1) % 4];
            vertices_.insert(vertices_.end(), {glm::vec4(b, 1), glm::vec4(a, 1), far(a),
                                               glm::vec4(b, 1), far(a), far(b)});
          }
        }
      }
    }
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    rasterizer_.count_depth_fail(vertices_, max_vertices_, counters_);
    return {ShadowMarkKind::kStencil, 0, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  ShadowSetup setup_;
  int size_ = 64;
  CubeDistanceMap map_;
  VolumeRasterizer rasterizer_;
  std::vector<float> texels_;
  std::vector<glm::vec3> points_;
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
