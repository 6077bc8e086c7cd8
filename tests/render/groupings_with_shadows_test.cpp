// Every quality grouping together with a shadow technique: the
// grouping's lit passes honour the technique's stencil marks (depth_fail) and its cube
// distance maps (shadow_map, the SHADOW_DISTANCE path), so each grouping's image darkens where
// the grouping-free renderer's does, and nowhere gets brighter; light-mapped static lights
// keep their baked shadows.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "frameplan/render/mesh.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/catalog.h"
#include "shadow_scenes.h"

namespace frameplan::render {
namespace {

using scene::Subsystem;

// Luma in 0..255 per pixel.
std::vector<double> luma(const Image& image) {
  std::vector<double> out(image.rgba.size() / 4);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = 0.299 * image.rgba[4 * i] + 0.587 * image.rgba[4 * i + 1] + 0.114 * image.rgba[4 * i + 2];
  }
  return out;
}

Image render(scene::SceneSpec spec, const std::string& technique_id) {
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  std::unique_ptr<ShadowTechnique> technique;
  if (!technique_id.empty()) {
    spec.effects[Subsystem::kShadows] = scene::EffectChoice{false, technique_id};
    technique = make_shadow_technique(technique_id);
  }
  RendererOptions options;
  options.check_errors = true;  // any GL error throws
  Image image;
  {
    Renderer r(*p, spec, load_mesh(spec.mesh), options);
    r.set_shadow_technique(technique.get());
    r.render_frame(2);
    image = r.read_image();
  }
  p->make_current();  // the technique's GL objects go with the context still current
  technique.reset();
  return image;
}

// Pixels darker by more than kDark levels with shadows than without: the shadow mask.
constexpr double kDark = 8.0;
// Brighter by more than kBright levels: must (almost) never happen.
constexpr double kBright = 3.0;

std::vector<bool> mask(const std::vector<double>& lit, const std::vector<double>& shadowed) {
  std::vector<bool> m(lit.size());
  for (std::size_t i = 0; i < lit.size(); ++i) m[i] = lit[i] - shadowed[i] > kDark;
  return m;
}

double share(const std::vector<bool>& m) {
  std::size_t n = 0;
  for (bool b : m) n += b ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(m.size());
}

// Intersection over union of two shadow masks.
double overlap(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t both = 0, any = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    both += (a[i] && b[i]) ? 1 : 0;
    any += (a[i] || b[i]) ? 1 : 0;
  }
  return any == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(any);
}

// Dynamic lights: every grouping shades them per pixel, so every grouping must show the
// technique's shadows.
TEST(GroupingsWithShadows, EveryGroupingDarkensWhereThePlainRendererDoes) {
  const scene::SceneSpec plain = testing::shadow_scene("car", 0, 2);
  for (const char* technique : {"depth_fail", "shadow_map"}) {
    const std::vector<bool> reference =
        mask(luma(render(plain, "")), luma(render(plain, technique)));
    // Two dynamic lights over two cars shadow 7.8% of the 160x90 image (measured).
    ASSERT_GT(share(reference), 0.05) << technique;
    for (Subsystem s : {Subsystem::kShading, Subsystem::kIllumination, Subsystem::kReflection,
                        Subsystem::kPost}) {
      for (std::string_view v : scene::variant_ids(s)) {
        const std::string name = std::string(scene::subsystem_name(s)) + "." + std::string(v);
        SCOPED_TRACE(name + " with " + technique);
        scene::SceneSpec spec = testing::shadow_scene("car", 0, 2);
        spec.effects[s] = scene::EffectChoice{false, std::string(v)};
        const std::vector<double> lit = luma(render(spec, ""));
        const std::vector<double> shadowed = luma(render(spec, technique));
        std::size_t brighter = 0;
        for (std::size_t i = 0; i < lit.size(); ++i) brighter += shadowed[i] - lit[i] > kBright ? 1 : 0;
        // Shadows only remove light: at most 0.2% of pixels (filtering at shadow edges
        // under blur and displacement) may come out brighter than kBright levels (measured:
        // none, in every grouping).
        EXPECT_LE(static_cast<double>(brighter) / static_cast<double>(lit.size()), 0.002);
        const std::vector<bool> m = mask(lit, shadowed);
        // Measured: shares 0.045-0.090 against 0.078; overlaps 0.85-1.0, except
        // illumination high (0.58), whose own local-light occlusion already darkens part
        // of the shadow before the technique does.
        EXPECT_GT(share(m), 0.5 * share(reference));
        // Where: the grouping's shadow covers the plain renderer's (its surfaces shade
        // differently, so the masks differ at the edges and in dim regions).
        EXPECT_GT(overlap(m, reference), 0.5);
      }
    }
  }
}

// Static lights at shading low and medium light the room through the light map, baked at
// setup with a soft occlusion by the objects' bounding spheres (shading_settings.h): the
// room's shadows of those lights are the baked ones, and the technique leaves the room as
// it is (its work for static lights is spent on the objects only). At high the per-pixel
// passes take the technique's shadows again.
TEST(GroupingsWithShadows, LightMappedRoomKeepsItsBakedShadowsOfStaticLights) {
  const scene::SceneSpec plain = testing::shadow_scene("car", 1, 0);
  const std::vector<bool> reference =
      mask(luma(render(plain, "")), luma(render(plain, "depth_fail")));
  ASSERT_GT(share(reference), 0.05);  // measured 0.111
  for (const char* v : {"low", "medium", "high"}) {
    SCOPED_TRACE(v);
    scene::SceneSpec spec = plain;
    spec.effects[Subsystem::kShading] = scene::EffectChoice{false, v};
    const std::vector<double> lit = luma(render(spec, ""));
    const std::vector<double> shadowed = luma(render(spec, "depth_fail"));
    double inside = 0, outside = 0, darkening = 0;
    std::size_t n_inside = 0;
    for (std::size_t i = 0; i < lit.size(); ++i) {
      if (reference[i]) {
        inside += lit[i];
        darkening += lit[i] - shadowed[i];
        ++n_inside;
      } else {
        outside += lit[i];
      }
    }
    inside /= static_cast<double>(n_inside);
    outside /= static_cast<double>(lit.size() - n_inside);
    darkening /= static_cast<double>(n_inside);
    if (std::string(v) == "high") {
      EXPECT_GT(darkening, 40.0);  // measured 81.8 levels
    } else {
      // Measured: 0.00 levels of darkening; the baked map is 27% (low) and 24% (medium)
      // darker inside the plain renderer's shadow than outside it.
      EXPECT_LT(darkening, 0.5);
      EXPECT_LT(inside, 0.85 * outside);
    }
  }
}

}  // namespace
}  // namespace frameplan::render
