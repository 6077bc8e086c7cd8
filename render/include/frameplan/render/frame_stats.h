// FrameStats: what one frame cost and how much work it did (docs/design.md decision 3).
//
// Times are wall clock (std::chrono::steady_clock) around the work with glFinish at
// both edges, since llvmpipe's timer queries do not see its CPU-side work. With pass
// timing on, each pass is bracketed by glFinish too (this serialises passes, which is
// what a per-pass cost model needs); with it off only the frame is.
//
// Counters: fragments are GL_SAMPLES_PASSED occlusion queries around each pass
// (samples that passed depth and stencil tests); draw calls and triangles are what the
// renderer and the shadow technique submitted. Silhouette edges and shadow-volume
// triangles come from the shadow technique (0 without one).
#pragma once

#include <cstdint>
#include <vector>

namespace frameplan::render {

struct FrameCounters {
  std::int64_t draw_calls = 0;
  std::int64_t triangles = 0;            // submitted (instances x triangles)
  std::int64_t fragments = 0;            // all passes
  std::int64_t fragments_ambient = 0;    // depth/ambient pass
  std::int64_t fragments_lighting = 0;   // all additive light passes
  std::int64_t silhouette_edges = 0;     // from the shadow technique
  std::int64_t shadow_volume_triangles = 0;  // from the shadow technique
  std::int64_t shadow_draw_calls = 0;    // included in draw_calls
};

// What the quality groupings (shading, illumination, reflection, post; renderer.h)
// built and did. Resources are counted at setup and are the same every frame; a
// subsystem the spec does not name builds nothing, so they stay 0 (docs/design.md: simulate
// only the effects a scene calls for).
struct GroupingCounters {
  int programs = 0;                   // GL programs the groupings built
  int textures = 0;                   // procedural textures and light maps
  int cube_maps_allocated = 0;        // reflection cube maps
  int post_targets_allocated = 0;     // post-processing colour targets (incl. its output)
  int hdr_targets_allocated = 0;      // RGBA16F scene targets
  std::int64_t render_target_bytes = 0;  // the groupings' colour/depth targets and cube maps
  // Per frame:
  int passes = 0;                     // full-screen and cube-face passes
  int lights_shaded = 0;              // lighting passes (after the illumination selection)
  int cube_faces_rendered_gpu = 0;
  int cube_faces_uploaded = 0;        // faces rendered on the CPU and uploaded
};

struct FrameStats {
  std::int64_t frame = 0;   // the frame index rendered
  double frame_ms = 0;      // whole frame, glFinish at both edges
  double ambient_ms = 0;    // per-frame uploads, clear, depth/ambient pass (pass timing only)
  double prepare_ms = 0;    // the shadow technique's prepare step (pass timing only)
  double shadow_ms = 0;     // all lights' shadow steps (pass timing only)
  double lighting_ms = 0;   // all additive light passes (pass timing only)
  double reflection_ms = 0; // cube map (GPU faces or CPU render + upload) and the reflector
  double post_ms = 0;       // ambient occlusion, bloom, composite, tone mapping
  double extras_ms = 0;     // what Renderer::set_extra_draw drew (`run`: the particles)
  FrameCounters counters;
  GroupingCounters groupings;
  // Per light, in light order (sized once by the renderer).
  std::vector<double> light_shadow_ms;
  std::vector<double> light_lit_ms;
  std::vector<std::int64_t> light_fragments;
};

}  // namespace frameplan::render
