// The renderer on real contexts: passes, counters, determinism, both platforms, the
// shadow hook (stencil and cube-distance marks) and awkward input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "gl_functions.h"
#include "shadows/distance_map.h"
#include "test_scenes.h"

namespace frameplan::render {
namespace {

using testing::small_scene;

struct Rendered {
  Image image;
  FrameStats stats;
};

Rendered render_once(const scene::SceneSpec& spec, PlatformKind kind = PlatformKind::kOsmesa,
                     std::int64_t frame = 3, ShadowTechnique* technique = nullptr) {
  std::unique_ptr<Platform> p = create_platform(kind);
  RendererOptions options;
  options.check_errors = true;
  Renderer r(*p, spec, load_mesh(spec.mesh), options);
  r.set_shadow_technique(technique);
  Rendered out;
  out.stats = r.render_frame(frame);
  out.image = r.read_image();
  return out;
}

double brightness(const Image& image) {
  double sum = 0;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    sum += image.rgba[i] + image.rgba[i + 1] + image.rgba[i + 2];
  }
  return sum / static_cast<double>(image.rgba.size() / 4);
}

TEST(Renderer, CountersFollowThePassStructure) {
  // 2 draw calls per pass (room, then every object instanced), 1 + lights passes.
  const scene::SceneSpec spec = small_scene("car", 2, 3, 4);
  const Rendered r = render_once(spec);
  const int lights = 5;
  EXPECT_EQ(r.stats.counters.draw_calls, 2 * (1 + lights));
  EXPECT_EQ(r.stats.counters.triangles, (12 + 4 * 1628) * (1 + lights));
  // The room fills the screen, so every pixel passes the ambient pass at least once.
  EXPECT_GE(r.stats.counters.fragments_ambient, 160 * 90);
  EXPECT_GT(r.stats.counters.fragments_lighting, 0);
  EXPECT_EQ(r.stats.counters.fragments,
            r.stats.counters.fragments_ambient + r.stats.counters.fragments_lighting);
  ASSERT_EQ(r.stats.light_fragments.size(), 5u);
  // Depth EQUAL: each light pass shades each visible pixel exactly once.
  for (std::int64_t f : r.stats.light_fragments) EXPECT_EQ(f, 160 * 90);
  EXPECT_EQ(r.stats.counters.silhouette_edges, 0);
  EXPECT_EQ(r.stats.counters.shadow_volume_triangles, 0);
  EXPECT_GT(r.stats.frame_ms, 0.0);
  EXPECT_GE(r.stats.frame_ms + 1e-9, r.stats.ambient_ms + r.stats.lighting_ms);
}

TEST(Renderer, ZeroLightsIsAmbientOnly) {
  const Rendered r = render_once(small_scene("shapes", 0, 0, 2));
  EXPECT_EQ(r.stats.counters.draw_calls, 2);
  EXPECT_EQ(r.stats.counters.fragments_lighting, 0);
  EXPECT_GE(r.stats.counters.fragments_ambient, 160 * 90);
  EXPECT_GT(brightness(r.image), 5.0);  // ambient 0.12 x albedo, not black
  const Rendered lit = render_once(small_scene("shapes", 1, 0, 2));
  EXPECT_GT(brightness(lit.image), brightness(r.image) + 5.0);  // lights add
}

TEST(Renderer, SixtyFourLightsWithoutGlErrors) {
  const scene::SceneSpec spec = small_scene("tiger", 32, 32, 3);
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  RendererOptions options;
  options.check_errors = true;  // glGetError after every pass: throws on an error
  Renderer r(*p, spec, load_mesh(spec.mesh), options);
  FrameStats stats;
  for (int frame = 0; frame < 2; ++frame) ASSERT_NO_THROW(r.render_frame(frame, stats));
  EXPECT_EQ(stats.counters.draw_calls, 2 * 65);
  EXPECT_EQ(stats.light_lit_ms.size(), 64u);
  for (std::int64_t f : stats.light_fragments) EXPECT_GT(f, 0);
  EXPECT_EQ(p->gl().GetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(Renderer, SameSeedSameBytes) {
  const scene::SceneSpec spec = small_scene("battleship", 1, 2, 3);
  const Rendered a = render_once(spec);
  const Rendered b = render_once(spec);
  EXPECT_EQ(a.image.rgba, b.image.rgba);
  scene::SceneSpec other = spec;
  other.seed = 6;
  const Rendered c = render_once(other);
  EXPECT_NE(a.image.rgba, c.image.rgba);  // the seed places things
}

TEST(Renderer, AFrameDependsOnlyOnItsIndex) {
  const scene::SceneSpec spec = small_scene("car", 0, 2, 1);
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  Renderer r(*p, spec, load_mesh(spec.mesh));
  FrameStats stats;
  r.render_frame(7, stats);
  const Image first = r.read_image();
  r.render_frame(8, stats);
  const Image next = r.read_image();
  EXPECT_NE(first.rgba, next.rgba);  // dynamic lights moved
  r.render_frame(7, stats);
  EXPECT_EQ(r.read_image().rgba, first.rgba);
}

TEST(Renderer, OsmesaAndEglGiveTheSameImage) {
  // Same llvmpipe behind both: tolerance max channel difference 1 and at most 0.5% of
  // pixels differing at all (in practice they are identical).
  const scene::SceneSpec spec = small_scene("shapes", 1, 2, 4);
  const Rendered a = render_once(spec, PlatformKind::kOsmesa);
  const Rendered b = render_once(spec, PlatformKind::kEgl);
  const ImageDiff d = compare_images(a.image, b.image);
  ASSERT_TRUE(d.same_size);
  EXPECT_LE(d.max_channel_diff, 1);
  EXPECT_LE(d.differing_share, 0.005);
  EXPECT_EQ(a.stats.counters.fragments, b.stats.counters.fragments);
}

TEST(Renderer, ImageIsUpright) {
  // No lights: walls are one flat ambient colour, (0.80, 0.78, 0.74) x 0.12 x 255. A
  // fixed camera at the origin looks along +z at one object placed above the line of
  // sight: every non-wall pixel must be in the top half of the image (rows run top down).
  scene::SceneSpec spec = small_scene("car", 0, 0, 1);
  spec.camera = scene::CameraSpec{{0, 0, 0}, {0, 0, 1}, 60};
  spec.mesh_position = scene::Vec3{0, 8, 25};
  const Rendered r = render_once(spec);
  const Image& image = r.image;
  int top = 0, bottom = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* px = &image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4];
      const bool wall = std::abs(px[0] - 24) <= 1 && std::abs(px[1] - 24) <= 1 &&
                        std::abs(px[2] - 23) <= 1;
      if (!wall) (y < image.height / 2 ? top : bottom)++;
    }
  }
  EXPECT_GT(top, 50);
  EXPECT_EQ(bottom, 0);
}

TEST(Renderer, DegenerateObjTriangleIsHarmless) {
  const std::string path = ::testing::TempDir() + "/frameplan_render_degenerate_scene.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 0 0 1\n"
                         "f 1 2 3\nf 1 2 4\nf 2 2 3\nf 1 3 5\nf 1 5 2\nf 2 5 3\n";
  scene::SceneSpec spec = small_scene("car", 1, 1, 2);
  spec.mesh = path;
  const Rendered r = render_once(spec);  // check_errors on
  EXPECT_EQ(r.stats.counters.triangles, (12 + 2 * 6) * 3);
  EXPECT_GT(r.stats.counters.fragments, 0);
  EXPECT_GT(brightness(r.image), 5.0);
}

// Marks the left half of the screen as shadowed in the stencil for every light.
class LeftHalfStencilShadow final : public ShadowTechnique {
 public:
  std::string_view variant_id() const override { return "test_left_half"; }
  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    ++setups_;
  }
  void prepare_frame(const ShadowFrame& frame) override {
    counters_ = {};
    lights_seen_ = static_cast<int>(frame.lights.size());
  }
  ShadowMark mark_shadow(int, const ShadowFrame&) override {
    const gl::Functions& gl = *setup_.gl;
    gl.Enable(GL_SCISSOR_TEST);
    gl.Scissor(0, 0, setup_.width / 2, setup_.height);
    gl.StencilMask(0xff);
    gl.ClearStencil(1);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    gl.ClearStencil(0);
    gl.Disable(GL_SCISSOR_TEST);
    counters_.silhouette_edges += 7;
    counters_.shadow_volume_triangles += 3;
    return {ShadowMarkKind::kStencil, 0, 0};
  }
  ShadowCounters counters() const override { return counters_; }
  int setups_ = 0;
  int lights_seen_ = 0;

 private:
  ShadowSetup setup_;
  ShadowCounters counters_;
};

// A distance map holding one distance everywhere: the six unfitted cube views, 1x1 each.
class UniformCubeShadow final : public ShadowTechnique {
 public:
  explicit UniformCubeShadow(float distance) : distance_(distance) {}
  ~UniformCubeShadow() override {
    if (views_.texture != 0) gl_->DeleteTextures(1, &views_.texture);
  }
  std::string_view variant_id() const override { return "test_uniform_cube"; }
  void setup(const ShadowSetup& setup) override {
    gl_ = setup.gl;
    GLuint texture = 0;
    gl_->GenTextures(1, &texture);
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, texture);
    gl_->TexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_R32F, 1, 1, 6);
    for (int face = 0; face < 6; ++face) {
      gl_->TexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, face, 1, 1, 1, GL_RED, GL_FLOAT, &distance_);
    }
    gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, 0);
    views_.texture = texture;
  }
  void prepare_frame(const ShadowFrame&) override {}
  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const GLuint texture = views_.texture;
    views_ = shadows::fit_distance_views(frame.lights[static_cast<std::size_t>(light_index)].position,
                                         {}, 1, false, 0.05f, 400.0f);
    views_.texture = texture;
    return {ShadowMarkKind::kDistanceMap, &views_, 0.05f};
  }
  ShadowCounters counters() const override { return {}; }

 private:
  const gl::Functions* gl_ = nullptr;
  DistanceViews views_;
  float distance_;
};

TEST(ShadowHook, StencilMarkKeepsShadowedPixelsAmbient) {
  const scene::SceneSpec lit_spec = small_scene("car", 1, 1, 4);
  scene::SceneSpec dark_spec = lit_spec;
  dark_spec.static_lights = dark_spec.dynamic_lights = 0;
  LeftHalfStencilShadow technique;
  const Rendered shadowed = render_once(lit_spec, PlatformKind::kOsmesa, 3, &technique);
  const Rendered ambient = render_once(dark_spec);
  const Rendered unshadowed = render_once(lit_spec);
  EXPECT_EQ(technique.setups_, 1);
  EXPECT_EQ(technique.lights_seen_, 2);
  const int w = 160, h = 90;
  double right_gain = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 4;
      for (int c = 0; c < 3; ++c) {
        if (x < w / 2) {
          ASSERT_EQ(shadowed.image.rgba[i + c], ambient.image.rgba[i + c]) << x << "," << y;
        } else {
          ASSERT_EQ(shadowed.image.rgba[i + c], unshadowed.image.rgba[i + c]) << x << "," << y;
          right_gain += shadowed.image.rgba[i + c] - ambient.image.rgba[i + c];
        }
      }
    }
  }
  EXPECT_GT(right_gain, 0.0);
  // Lit fragments: only the right half passes the stencil test.
  for (std::int64_t f : shadowed.stats.light_fragments) EXPECT_EQ(f, (w - w / 2) * h);
  EXPECT_EQ(shadowed.stats.counters.silhouette_edges, 14);
  EXPECT_EQ(shadowed.stats.counters.shadow_volume_triangles, 6);
}

TEST(ShadowHook, CubeDistanceMarkShadowsWhatIsFartherThanStored) {
  const scene::SceneSpec lit_spec = small_scene("shapes", 2, 0, 2);
  scene::SceneSpec dark_spec = lit_spec;
  dark_spec.static_lights = 0;
  const Mesh mesh = load_mesh(lit_spec.mesh);
  // The techniques' textures live in this platform's context: they go before it does.
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  RendererOptions options;
  options.check_errors = true;
  auto render_with = [&](const scene::SceneSpec& spec, ShadowTechnique* technique) {
    Renderer r(*p, spec, mesh, options);
    r.set_shadow_technique(technique);
    Rendered out;
    out.stats = r.render_frame(3);
    out.image = r.read_image();
    return out;
  };
  UniformCubeShadow everything(0.0f);  // every fragment is farther than 0 + bias
  UniformCubeShadow nothing(1.0e9f);   // no fragment is
  const Rendered all_shadowed = render_with(lit_spec, &everything);
  const Rendered none_shadowed = render_with(lit_spec, &nothing);
  EXPECT_EQ(all_shadowed.image.rgba, render_with(dark_spec, nullptr).image.rgba);
  EXPECT_EQ(none_shadowed.image.rgba, render_with(lit_spec, nullptr).image.rgba);
  EXPECT_EQ(all_shadowed.stats.counters.fragments_lighting, 0);
  EXPECT_GT(none_shadowed.stats.counters.fragments_lighting, 0);
}

}  // namespace
}  // namespace frameplan::render
