#include "shading_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

namespace frameplan::render {
namespace {

std::uint32_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t seed) {
  std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

// Tiling value noise in [0, 1], `cells` cells across the texture.
float value_noise(float u, float v, int cells, std::uint32_t seed) {
  const float x = u * static_cast<float>(cells), y = v * static_cast<float>(cells);
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  auto at = [&](int i, int j) {
    const auto wi = static_cast<std::uint32_t>(((i % cells) + cells) % cells);
    const auto wj = static_cast<std::uint32_t>(((j % cells) + cells) % cells);
    return static_cast<float>(hash(wi, wj, seed) & 0xffffu) / 65535.0f;
  };
  const float sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const float a = at(x0, y0) + (at(x0 + 1, y0) - at(x0, y0)) * sx;
  const float b = at(x0, y0 + 1) + (at(x0 + 1, y0 + 1) - at(x0, y0 + 1)) * sx;
  return a + (b - a) * sy;
}

float fbm(float u, float v, std::uint32_t seed) {
  return 0.5f * value_noise(u, v, 8, seed) + 0.3f * value_noise(u, v, 16, seed + 1) +
         0.2f * value_noise(u, v, 32, seed + 2);
}

// Height in [0, 1]: 4 x 4 bevelled tiles with grout, plus a little noise.
float tile_height(float u, float v) {
  const float tu = u * 4.0f - std::floor(u * 4.0f), tv = v * 4.0f - std::floor(v * 4.0f);
  const float edge = std::min(std::min(tu, 1 - tu), std::min(tv, 1 - tv));
  const float bevel = std::clamp((edge - 0.03f) / 0.08f, 0.0f, 1.0f);
  return 0.15f + 0.75f * bevel + 0.1f * fbm(u, v, 7);
}

std::uint8_t to_byte(float x) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f));
}

GLuint make_texture(const gl::Functions& gl, GLenum internal_format, int w, int h, GLenum type,
                    const void* data, GLint wrap) {
  GLuint t = 0;
  gl.GenTextures(1, &t);
  gl.BindTexture(GL_TEXTURE_2D, t);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal_format), w, h, 0, GL_RGBA, type, data);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  return t;
}

}  // namespace

void ShadingSettings::validate() const {
  auto check = [](bool ok, const char* field, const std::string& range) {
    if (!ok) throw std::invalid_argument(std::string("shading settings: ") + field + " must be in " + range);
  };
  check(light_map_texels >= 4 && light_map_texels <= 1024, "light_map_texels", "[4, 1024]");
  check(fog_density >= 0 && fog_density <= 1, "fog_density", "[0, 1]");
  check(exposure > 0 && exposure <= 1e6f, "exposure", "(0, 1e6]");
  check(parallax_scale >= 0 && parallax_scale <= 0.5f, "parallax_scale", "[0, 0.5]");
  check(parallax_max_steps >= 8 && parallax_max_steps <= 64, "parallax_max_steps", "[8, 64]");
  check(light_intensity > 0 && light_intensity <= 1e6f, "light_intensity", "(0, 1e6]");
}

std::vector<std::uint8_t> make_albedo_detail(int size) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(size) * size * 4);
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      const float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(size);
      const float v = (static_cast<float>(j) + 0.5f) / static_cast<float>(size);
      const float h = tile_height(u, v);
      const float n = fbm(u, v, 3);
      const float shade = 0.78f + 0.22f * n - (h < 0.3f ? 0.15f : 0.0f);  // darker grout
      std::uint8_t* p = out.data() + (static_cast<std::size_t>(j) * size + i) * 4;
      p[0] = to_byte(shade * 1.02f);
      p[1] = to_byte(shade);
      p[2] = to_byte(shade * 0.97f);
      p[3] = to_byte(0.3f + 0.6f * fbm(u, v, 11));  // gloss
    }
  }
  return out;
}

std::vector<std::uint8_t> make_normal_height(int size) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(size) * size * 4);
  const float step = 1.0f / static_cast<float>(size);
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      const float u = (static_cast<float>(i) + 0.5f) * step;
      const float v = (static_cast<float>(j) + 0.5f) * step;
      const float h = tile_height(u, v);
      // Slopes per texture unit, scaled as if the height spanned 1/40 of a tile.
      const float du = (tile_height(u + step, v) - tile_height(u - step, v)) / (2 * step) * 0.025f;
      const float dv = (tile_height(u, v + step) - tile_height(u, v - step)) / (2 * step) * 0.025f;
      const glm::vec3 n = glm::normalize(glm::vec3(-du, -dv, 1.0f));
      std::uint8_t* p = out.data() + (static_cast<std::size_t>(j) * size + i) * 4;
      p[0] = to_byte(n.x * 0.5f + 0.5f);
      p[1] = to_byte(n.y * 0.5f + 0.5f);
      p[2] = to_byte(n.z * 0.5f + 0.5f);
      p[3] = to_byte(h);
    }
  }
  return out;
}

std::vector<float> bake_light_map(int texels, float room_size, std::span<const PointLight> lights,
                                  std::span<const glm::vec4> spheres) {
  const int w = 6 * texels;
  std::vector<float> out(static_cast<std::size_t>(w) * texels * 4, 0.0f);
  const float h = 0.5f * room_size;
  for (int wall = 0; wall < 6; ++wall) {
    const int axis = wall / 2;
    const float inward = wall % 2 == 0 ? 1.0f : -1.0f;
    glm::vec3 normal(0.0f);
    normal[axis] = inward;
    const int a0 = axis == 0 ? 1 : 0;
    const int a1 = axis == 2 ? 1 : 2;
    for (int j = 0; j < texels; ++j) {
      for (int i = 0; i < texels; ++i) {
        glm::vec3 p(0.0f);
        p[axis] = -inward * h;
        p[a0] = ((static_cast<float>(i) + 0.5f) / static_cast<float>(texels) - 0.5f) * room_size;
        p[a1] = ((static_cast<float>(j) + 0.5f) / static_cast<float>(texels) - 0.5f) * room_size;
        glm::vec3 sum(0.0f);
        for (const PointLight& light : lights) {
          const glm::vec3 to_light = light.position - p;
          const float d = glm::length(to_light);
          const glm::vec3 l = to_light / std::max(d, 1e-4f);
          const float ndl = std::max(glm::dot(normal, l), 0.0f);
          if (ndl <= 0) continue;
          const float q = d / light.range;
          float vis = 1.0f;
          for (const glm::vec4& s : spheres) {
            const glm::vec3 pc = glm::vec3(s) - p;
            if (glm::dot(pc, pc) < s.w * s.w) continue;
            const float t = std::clamp(glm::dot(pc, l), 0.0f, d);
            const float dist = glm::length(pc - l * t);
            const float x = std::clamp((dist - 0.5f * s.w) / (0.5f * s.w), 0.0f, 1.0f);
            vis *= x * x * (3 - 2 * x);
          }
          sum += light.color * (ndl * vis / (1.0f + q * q));
        }
        float* o = out.data() + (static_cast<std::size_t>(j) * w + wall * texels + i) * 4;
        o[0] = sum.r;
        o[1] = sum.g;
        o[2] = sum.b;
        o[3] = 1.0f;
      }
    }
  }
  return out;
}

ShadingStage::ShadingStage(const gl::Functions& gl, const GroupingPlan& plan,
                           const ShadingSettings& settings, float room_size,
                           std::span<const PointLight> static_lights,
                           std::span<const glm::vec4> occluders)
    : gl_(gl) {
  const int n = kProceduralTextureSize;
  const std::vector<std::uint8_t> albedo = make_albedo_detail(n);
  const std::vector<std::uint8_t> normal = make_normal_height(n);
  albedo_ = make_texture(gl, GL_RGBA8, n, n, GL_UNSIGNED_BYTE, albedo.data(), GL_REPEAT);
  normal_height_ = make_texture(gl, GL_RGBA8, n, n, GL_UNSIGNED_BYTE, normal.data(), GL_REPEAT);
  if (plan.light_map()) {
    const int t = settings.light_map_texels;
    const std::vector<float> map = bake_light_map(t, room_size, static_lights, occluders);
    light_map_ = make_texture(gl, GL_RGBA16F, 6 * t, t, GL_FLOAT, map.data(), GL_CLAMP_TO_EDGE);
  }
}

ShadingStage::~ShadingStage() {
  const GLuint textures[] = {albedo_, normal_height_, light_map_};
  for (GLuint t : textures) {
    if (t) gl_.DeleteTextures(1, &t);
  }
}

void ShadingStage::bind() const {
  gl_.ActiveTexture(GL_TEXTURE0 + kAlbedoTextureUnit);
  gl_.BindTexture(GL_TEXTURE_2D, albedo_);
  gl_.ActiveTexture(GL_TEXTURE0 + kNormalHeightTextureUnit);
  gl_.BindTexture(GL_TEXTURE_2D, normal_height_);
  if (light_map_) {
    gl_.ActiveTexture(GL_TEXTURE0 + kLightMapTextureUnit);
    gl_.BindTexture(GL_TEXTURE_2D, light_map_);
  }
  gl_.ActiveTexture(GL_TEXTURE0);
}

}  // namespace frameplan::render
