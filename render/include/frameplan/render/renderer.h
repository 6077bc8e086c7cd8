// Renderer: the thesis scene drawn with multi-light forward shading into an FBO.
//
// Built once from a spec (static VBOs/VAOs, programs, FBO, queries; nothing is
// allocated per frame), then render_frame(i) draws frame i of the script:
//   clear -> depth/ambient pass -> [shadow technique prepare] ->
//   per light: [technique marks shadow] -> additive lit pass (ONE,ONE; depth EQUAL).
// Each pass is two draw calls, all objects instanced then the room, so without a shadow
// technique a frame makes 2 x (1 + lights) draw calls and submits
// (12 + objects x mesh triangles) x (1 + lights) triangles.
//
// The frame is a pure function of (spec, frame index): frames can be rendered in any
// order and give the same pixels on the same platform.
#pragma once

#include <cstdint>
#include <memory>

#include "frameplan/render/frame_stats.h"
#include "frameplan/render/image.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shadow_technique.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

struct RendererOptions {
  // glFinish around every pass so FrameStats has per-pass times.
  bool time_passes = true;
  // glGetError after each pass (and framebuffer checks); a GL error throws
  // std::runtime_error naming the pass. Off in measurements.
  bool check_errors = false;
};

class Renderer {
 public:
  // The platform must outlive the renderer. `mesh` is the spec's mesh already loaded
  // (load_mesh(spec.mesh)); the renderer scales it as the script says. Throws
  // std::runtime_error when a GL object cannot be made (shader, FBO).
  Renderer(Platform& platform, const scene::SceneSpec& spec, const Mesh& mesh,
           const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Not owned; nullptr = no shadows. Calls technique->setup() at once.
  void set_shadow_technique(ShadowTechnique* technique);

  // Renders frame `frame` and fills `stats` (its vectors are sized on the first call).
  void render_frame(std::int64_t frame, FrameStats& stats);
  FrameStats render_frame(std::int64_t frame);

  // The last frame, upright (top row first).
  Image read_image();

  const SceneScript& script() const;
  const Mesh& mesh() const;  // as drawn (scaled)
  const EdgeAdjacency& adjacency() const;
  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::render
