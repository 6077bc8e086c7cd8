// The tables' screenshot column: each variant this build renders, in its reference scene,
// rendered once through the render API (render/run.h) and written as a PNG.
//
// Only subsystems the renderer draws get a screenshot (today the shadow algorithms,
// render/shadows/factory.h); the others' cells say "not rendered by this build". Small by
// default (320x180): a screenshot shows what the algorithm draws, not its speed.
#pragma once

#include <map>
#include <string>

#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::validate {

struct ScreenshotOptions {
  bool enabled = false;
  int width = 320, height = 180;
  render::PlatformKind platform = render::PlatformKind::kOsmesa;
  // The scene each variant is rendered in (its mesh, lights, casters); the resolution is
  // replaced by width x height.
  scene::SceneSpec scene;
  // "" or what is wrong.
  std::string validate() const;
};

// Renders every shadow variant this build implements and every shading, illumination,
// reflection and post grouping (each alone in the scene's effects) into
// `dir`/screenshots/<subsystem.variant>.png and returns qualified variant -> path
// relative to `dir`. Throws what run_scene throws.
std::map<std::string, std::string> render_screenshots(const ScreenshotOptions& options,
                                                      const std::string& dir);

}  // namespace frameplan::validate
