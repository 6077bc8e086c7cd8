// Particle rendering (thesis 4.3.6): particles as points, camera-facing quads or
// instanced meshes, drawn into a given framebuffer with a given view-projection, from the
// GPU particle buffer (gpu_particles.h) or from CPU structure-of-arrays positions.
//
// Modes (one draw call per emitter pool; every particle of a pool has the pool's size,
// colour and alpha, which the level has already compensated, particles/settings.h):
//   kPoints  square point sprites (GL_POINTS) whose side is the particle's size projected at
//            its centre: the same coverage as kQuads for small particles, one vertex each;
//   kQuads   camera-facing quads of edge size_m (instanced triangle strips, 4 vertices),
//            aligned with the view plane (right and up from the view-projection);
//   kMeshes  instanced octahedra of circumradius size_m / 2 (8 triangles), lit by a
//            headlight at `eye`, depth written: seen along an axis an octahedron covers half
//            of its quad (a diamond).
// Points and quads blend with alpha (source alpha, one minus source alpha) and test depth
// without writing it; meshes are opaque (alpha ignored).
//
// Counters: particles drawn and draw calls since the last reset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string_view>

namespace frameplan::sim::particles {
class ParticleSystem;
}

namespace frameplan::render {
class Platform;
}

namespace frameplan::render::particles {

class GpuParticleSystem;

enum class ParticleDrawMode { kPoints, kQuads, kMeshes };
std::string_view to_string(ParticleDrawMode mode);  // "points", "quads", "meshes"

// Positions of one pool's particles as structure of arrays (CPU memory).
struct ParticleBatch {
  const float* px = nullptr;
  const float* py = nullptr;
  const float* pz = nullptr;
  std::size_t count = 0;
  float size_m = 0.1f;
  float alpha = 1.0f;
  float color[3] = {1.0f, 1.0f, 1.0f};
};

struct ParticleDrawCounters {
  std::uint64_t particles_drawn = 0;
  std::uint64_t draw_calls = 0;
};

class ParticleRenderer {
 public:
  ParticleRenderer();
  ~ParticleRenderer();
  ParticleRenderer(const ParticleRenderer&) = delete;
  ParticleRenderer& operator=(const ParticleRenderer&) = delete;

  // Builds the programs; `width` x `height` is the viewport of every draw. The platform's
  // context must be current whenever the renderer is used. Throws std::invalid_argument
  // for a non-positive size, std::runtime_error when a shader does not build.
  void setup(Platform& platform, int width, int height);
  bool ready() const;

  // Draw into framebuffer `framebuffer` (a GL framebuffer name; 0 = the default one).
  // Throws std::logic_error before setup().
  void draw(unsigned int framebuffer, const glm::mat4& view_proj, const glm::vec3& eye, ParticleDrawMode mode,
            const ParticleBatch& batch);
  void draw(unsigned int framebuffer, const glm::mat4& view_proj, const glm::vec3& eye, ParticleDrawMode mode,
            const sim::particles::ParticleSystem& system);
  // Straight from the GPU particle buffer (no copy); the system must live on this platform.
  void draw(unsigned int framebuffer, const glm::mat4& view_proj, const glm::vec3& eye, ParticleDrawMode mode,
            const GpuParticleSystem& system);

  const ParticleDrawCounters& counters() const;
  void reset_counters();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::render::particles
