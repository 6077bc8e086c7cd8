#include "frameplan/validate/report_screenshots.h"

#include <filesystem>

#include "frameplan/render/image.h"
#include "frameplan/render/run.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/catalog.h"

namespace frameplan::validate {

std::string ScreenshotOptions::validate() const {
  if (width < 16 || height < 16 || width > scene::kMaxResolution ||
      height > scene::kMaxResolution) {
    return "screenshot resolution " + std::to_string(width) + "x" + std::to_string(height) +
           ": expected 16 to " + std::to_string(scene::kMaxResolution) + " pixels a side";
  }
  return "";
}

std::map<std::string, std::string> render_screenshots(const ScreenshotOptions& options,
                                                      const std::string& dir) {
  if (const std::string problem = options.validate(); !problem.empty()) {
    throw std::invalid_argument(problem);
  }
  std::filesystem::create_directories(std::filesystem::path(dir) / "screenshots");
  std::map<std::string, std::string> out;
  render::RunOptions run;
  run.platform = options.platform;
  run.frames = 1;
  run.warmup = 1;
  run.time_passes = false;
  run.keep_image = true;
  // One screenshot per drawn variant: the scene with that variant alone in its effects.
  auto shoot = [&](scene::Subsystem s, std::string_view v) {
    scene::SceneSpec spec = options.scene;
    spec.width = options.width;
    spec.height = options.height;
    spec.effects.clear();
    spec.effects[s] = scene::EffectChoice{false, std::string(v)};
    const render::RunSummary summary = render::run_scene(spec, run);
    const std::string qualified = scene::qualified_name(s, v);
    const std::string rel = "screenshots/" + qualified + ".png";
    render::write_png(summary.image, (std::filesystem::path(dir) / rel).string());
    out[qualified] = rel;
  };
  for (std::string_view v : render::implemented_shadow_variants()) shoot(scene::Subsystem::kShadows, v);
  // The quality groupings (Tables 4.3, 4.5, 4.7, 4.12: the thesis's screenshot column).
  for (const scene::Subsystem s : {scene::Subsystem::kShading, scene::Subsystem::kIllumination,
                                   scene::Subsystem::kReflection, scene::Subsystem::kPost}) {
    for (std::string_view level : scene::levels(s)) shoot(s, level);
  }
  return out;
}

}  // namespace frameplan::validate
