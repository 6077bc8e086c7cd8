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
// Quality groupings (CLAIMS.md SQ, LI, RR, PP): when the spec names `shading`,
// `illumination`, `reflection` or `post` with a fixed variant, the renderer builds that
// subsystem's passes at construction (programs, procedural textures, light map, cube map,
// post targets; shading/shading_settings.h, lighting/illumination.h,
// reflection/reflection_settings.h, post/post_settings.h say what each level does):
//   base pass (ambient; + light map and directional light with shading) ->
//   [shading high+: SSAO multiplies the base pass] -> [shadow technique] ->
//   per selected light: additive lit pass (the shading/illumination model) ->
//   [reflection: cube map (GPU faces, or CPU render + upload), reflective sphere] ->
//   [post and/or HDR: bloom, SSAO, displacement, DOF, halos, motion blur, tone map into
//   the output target].
// A subsystem the spec does not name (or names `auto`, which the selector resolves, not
// the renderer) builds nothing: FrameStats::groupings counts what was built. With none
// named the frame is exactly the pipeline above without the bracketed steps.
//
// The frame is a pure function of (spec, frame index): frames can be rendered in any
// order and give the same pixels on the same platform.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "frameplan/render/frame_stats.h"
#include "frameplan/render/image.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/lighting/illumination.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/post/post_settings.h"
#include "frameplan/render/reflection/reflection_settings.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shading/shading_settings.h"
#include "frameplan/render/shadow_technique.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

struct RendererOptions {
  // glFinish around every pass so FrameStats has per-pass times.
  bool time_passes = true;
  // glGetError after each pass (and framebuffer checks); a GL error throws
  // std::runtime_error naming the pass. Off in measurements.
  bool check_errors = false;
  // The groupings' settings, used only for the subsystems the spec names. Validated by
  // the constructor (std::invalid_argument).
  ShadingSettings shading;
  IlluminationSettings illumination;
  ReflectionSettings reflection;
  PostSettings post;
};

class Renderer {
 public:
  // The platform must outlive the renderer. `mesh` is the spec's mesh already loaded
  // (load_mesh(spec.mesh)); the renderer scales it as the script says. Throws
  // std::runtime_error when a GL object cannot be made (shader, FBO),
  // std::invalid_argument for bad grouping settings or an unknown grouping variant.
  Renderer(Platform& platform, const scene::SceneSpec& spec, const Mesh& mesh,
           const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Not owned; nullptr = no shadows. Calls technique->setup() at once.
  void set_shadow_technique(ShadowTechnique* technique);

  // Per-frame replacements for what the script says (the frame harness's timelines,
  // measure/timeline.h): the camera, and the positions of some lights. Not owned; read
  // by every render_frame while set; nullptr = the script alone. Lights keep their
  // colour, range and static/dynamic kind; light_positions[i] replaces light i's position
  // where light_pinned[i] != 0 (both vectors hold light_count() entries, or are empty).
  struct FrameOverrides {
    bool has_camera = false;
    CameraState camera;  // position, target, fov, view and projection, used as given
    std::vector<std::uint8_t> light_pinned;
    std::vector<glm::vec3> light_positions;
  };
  // Throws std::invalid_argument when the light vectors are neither empty nor
  // light_count() long.
  void set_frame_overrides(const FrameOverrides* overrides);

  // Moves the objects, one transform per object in script order (a simulation placed
  // them): the instances drawn and the occluders the groupings read follow from the next
  // frame. A shadow technique set up before keeps the casters it was set up with (its setup
  // bakes them, shadow_technique.h): set it again to follow. Throws std::invalid_argument
  // for another count.
  void set_object_transforms(std::span<const glm::mat4> world_from_object);

  // Something more to draw into the scene target each frame (`run` draws the particles):
  // called after the lit passes and the reflection, before post-processing, with the scene
  // framebuffer bound, its depth kept, and the frame's camera. Timed as
  // FrameStats::extras_ms with pass timing; what it draws it adds to `counters` (the
  // frame's draw calls and triangles). Empty: nothing.
  struct ExtraDrawContext {
    unsigned int framebuffer = 0;
    glm::mat4 view_proj{1.0f};
    glm::vec3 eye{0.0f};
    int width = 0, height = 0;
    FrameCounters* counters = nullptr;
  };
  void set_extra_draw(std::function<void(const ExtraDrawContext&)> draw);

  // Renders frame `frame` and fills `stats` (its vectors are sized on the first call).
  void render_frame(std::int64_t frame, FrameStats& stats);
  FrameStats render_frame(std::int64_t frame);

  // The last frame, upright (top row first): the output target (post/tone map) when
  // one is built, else the scene target.
  Image read_image();
  // The last frame's output as RGBA floats, upright; only with shading very_high and
  // ShadingSettings::float_output (else throws std::logic_error).
  std::vector<float> read_float_output();
  // The scene target before post-processing and tone mapping, RGBA floats, upright
  // (the RGBA16F HDR values with shading very_high; [0, 1] otherwise).
  std::vector<float> read_scene_float();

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
