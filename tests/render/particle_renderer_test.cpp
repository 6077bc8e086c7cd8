// The particle renderer draws known particles into a framebuffer: the covered pixels match
// the projected size and position, and the modes differ as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <vector>

#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/particles/particle_renderer.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/particles/particle_system.h"
#include "gl_functions.h"

namespace frameplan::render::particles {
namespace {

constexpr int kW = 160, kH = 90;
constexpr float kFovY = 1.0471976f;  // 60 degrees
constexpr float kDistance = 5.0f;

std::unique_ptr<Platform>& platform() {
  static std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  p->make_current();
  return p;
}

// An RGBA8 + depth framebuffer of kW x kH.
class Target {
 public:
  explicit Target(const gl::Functions& gl) : gl_(gl) {
    gl.GenFramebuffers(1, &fbo_);
    gl.GenRenderbuffers(2, rb_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb_[0]);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kW, kH);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb_[1]);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, kW, kH);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_[0]);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rb_[1]);
    EXPECT_EQ(gl.CheckFramebufferStatus(GL_FRAMEBUFFER), static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
    clear();
  }
  ~Target() {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteRenderbuffers(2, rb_);
  }
  void clear() {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.ClearColor(0, 0, 0, 1);
    gl_.ClearDepth(1.0);
    gl_.DepthMask(GL_TRUE);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
  GLuint fbo() const { return fbo_; }
  // Pixels whose red channel is lit, their count and centroid (x right, y up).
  struct Coverage {
    int pixels = 0;
    double cx = 0, cy = 0;
  };
  Coverage coverage() const {
    std::vector<unsigned char> rgba(static_cast<std::size_t>(kW * kH * 4));
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.ReadPixels(0, 0, kW, kH, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    Coverage c;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        if (rgba[static_cast<std::size_t>((y * kW + x) * 4)] > 20) {
          ++c.pixels;
          c.cx += x + 0.5;
          c.cy += y + 0.5;
        }
      }
    }
    if (c.pixels > 0) {
      c.cx /= c.pixels;
      c.cy /= c.pixels;
    }
    return c;
  }

 private:
  const gl::Functions& gl_;
  GLuint fbo_ = 0;
  GLuint rb_[2] = {0, 0};
};

glm::mat4 view_proj() {
  const glm::mat4 proj = glm::perspective(kFovY, static_cast<float>(kW) / kH, 0.1f, 100.0f);
  const glm::mat4 view = glm::lookAt(glm::vec3(0, 0, kDistance), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
  return proj * view;
}

// Pixels per metre at the distance of the origin.
double pixels_per_m() { return kH / (2.0 * kDistance * std::tan(0.5 * kFovY)); }

struct Drawn {
  Target::Coverage coverage;
  ParticleDrawCounters counters;
};

Drawn draw_one(ParticleDrawMode mode, float x, float size) {
  Target target(platform()->gl());
  ParticleRenderer r;
  r.setup(*platform(), kW, kH);
  const float px[1] = {x}, py[1] = {0.0f}, pz[1] = {0.0f};
  ParticleBatch b{px, py, pz, 1, size, 1.0f, {1.0f, 0.5f, 0.2f}};
  r.draw(target.fbo(), view_proj(), glm::vec3(0, 0, kDistance), mode, b);
  return {target.coverage(), r.counters()};
}

TEST(ParticleRenderer, QuadCoversItsProjectedSquareAtItsPosition) {
  const float size = 1.0f;
  const double side = size * pixels_per_m();  // 15.6 px
  const Drawn d = draw_one(ParticleDrawMode::kQuads, 1.0f, size);
  // Area within one pixel row/column of the exact square: |A - s^2| <= 2 s + 1.
  EXPECT_NEAR(d.coverage.pixels, side * side, 2 * side + 1);
  EXPECT_NEAR(d.coverage.cx, 0.5 * kW + 1.0 * pixels_per_m(), 0.75);
  EXPECT_NEAR(d.coverage.cy, 0.5 * kH, 0.75);
  EXPECT_EQ(d.counters.particles_drawn, 1u);
  EXPECT_EQ(d.counters.draw_calls, 1u);
}

TEST(ParticleRenderer, PointsCoverWhatQuadsCoverAndMeshesHalf) {
  const float size = 1.2f;
  const double side = size * pixels_per_m();
  const Drawn points = draw_one(ParticleDrawMode::kPoints, 0.0f, size);
  const Drawn quads = draw_one(ParticleDrawMode::kQuads, 0.0f, size);
  const Drawn meshes = draw_one(ParticleDrawMode::kMeshes, 0.0f, size);
  EXPECT_NEAR(points.coverage.pixels, side * side, 2 * side + 1);
  EXPECT_NEAR(quads.coverage.pixels, side * side, 2 * side + 1);
  // The octahedron seen along an axis is a diamond: half the square (edges: 2 s + 1 px).
  EXPECT_NEAR(meshes.coverage.pixels, 0.5 * side * side, 2 * side + 1);
  EXPECT_LT(meshes.coverage.pixels, 0.75 * quads.coverage.pixels);
  for (const Drawn* d : {&points, &quads, &meshes}) {
    EXPECT_NEAR(d->coverage.cx, 0.5 * kW, 0.75);
    EXPECT_NEAR(d->coverage.cy, 0.5 * kH, 0.75);
  }
}

TEST(ParticleRenderer, NothingToDrawDrawsNothing) {
  const Drawn d = draw_one(ParticleDrawMode::kQuads, 100.0f, 0.5f);  // off screen
  EXPECT_EQ(d.coverage.pixels, 0);
  Target target(platform()->gl());
  ParticleRenderer r;
  r.setup(*platform(), kW, kH);
  ParticleBatch empty;
  r.draw(target.fbo(), view_proj(), glm::vec3(0, 0, kDistance), ParticleDrawMode::kPoints, empty);
  EXPECT_EQ(r.counters().draw_calls, 0u);
  EXPECT_EQ(target.coverage().pixels, 0);
}

TEST(ParticleRenderer, BadUseIsAClearError) {
  ParticleRenderer r;
  ParticleBatch b;
  EXPECT_THROW(r.draw(0, view_proj(), glm::vec3(0), ParticleDrawMode::kQuads, b), std::logic_error);
  EXPECT_THROW(r.setup(*platform(), 0, 10), std::invalid_argument);
  EXPECT_FALSE(r.ready());
}

// The GPU buffer and the CPU arrays of the same system give the same picture.
TEST(ParticleRenderer, GpuBufferAndCpuArraysRenderTheSame) {
  namespace sp = sim::particles;
  sp::ParticleSettings s;
  s.seed = 3;
  sp::EmitterSettings e;
  e.rate_per_s = 2000;
  e.burst = 300;
  e.max_particles = 3000;
  e.time_to_live_min_s = 0.5;
  e.time_to_live_max_s = 2.0;
  e.velocity.kind = sp::VelocityKind::kSphere;
  e.velocity.speed_min_mps = 0.5;
  e.velocity.speed_max_mps = 2.0;
  e.size_m = 0.05;
  e.color[0] = 1.0f;
  sp::ParticleSystem cpu(s);
  GpuParticleSystem gpu(*platform(), s);
  cpu.add_emitter(e);
  gpu.add_emitter(e);
  for (int k = 0; k < 30; ++k) {
    cpu.step(1.0 / 60);
    gpu.step(1.0 / 60);
  }
  ParticleRenderer r;
  r.setup(*platform(), kW, kH);
  for (ParticleDrawMode mode : {ParticleDrawMode::kPoints, ParticleDrawMode::kQuads, ParticleDrawMode::kMeshes}) {
    Target a(platform()->gl()), b(platform()->gl());
    r.draw(a.fbo(), view_proj(), glm::vec3(0, 0, kDistance), mode, cpu);
    r.draw(b.fbo(), view_proj(), glm::vec3(0, 0, kDistance), mode, gpu);
    const auto ca = a.coverage(), cb = b.coverage();
    EXPECT_GT(ca.pixels, 100) << to_string(mode);
    // Positions agree to 1e-6 m; alpha 1, so draw order does not matter: equal to 1%.
    EXPECT_NEAR(ca.pixels, cb.pixels, 0.01 * ca.pixels) << to_string(mode);
  }
  EXPECT_EQ(r.counters().draw_calls, 6u);
  EXPECT_EQ(r.counters().particles_drawn, 6 * cpu.count());
}

}  // namespace
}  // namespace frameplan::render::particles
