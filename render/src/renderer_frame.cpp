// Drawing a frame: the lights and objects of this frame, the ambient pass, each light's
// shadow and lit pass, the reflection, the extra draw and post-processing, each pass timed;
// and reading the result back (renderer_impl.h).
#include "renderer_impl.h"

namespace frameplan::render {

void Renderer::Impl::upload_lights() {
  if (lights_ssbo == 0) return;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    float* d = light_data.data() + i * 8;
    d[0] = lights[i].position.x;
    d[1] = lights[i].position.y;
    d[2] = lights[i].position.z;
    d[3] = lights[i].range;
    d[4] = lights[i].color.r;
    d[5] = lights[i].color.g;
    d[6] = lights[i].color.b;
    d[7] = 1.0f;
  }
  gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, lights_ssbo);
  gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0,
                   static_cast<GLsizeiptr>(lights.size() * 8 * sizeof(float)), light_data.data());
  gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
}

void Renderer::Impl::move_objects(std::span<const glm::mat4> world_from_object) {
  script.set_object_transforms(world_from_object);
  const std::vector<InstanceData> instances = object_instances();
  if (!instances.empty()) {
    gl.BindBuffer(GL_ARRAY_BUFFER, mesh_instances);
    gl.BufferSubData(GL_ARRAY_BUFFER, 0,
                     static_cast<GLsizeiptr>(instances.size() * sizeof(InstanceData)),
                     instances.data());
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
  }
  for (std::size_t i = 0; i < occluders.size() && i < script.objects().size(); ++i) {
    const glm::vec3 c(script.objects()[i].world_from_object[3]);
    occluders[i] = glm::vec4(c, occluders[i].w);
  }
  if (occluder_ssbo != 0 && occluder_count > 0) {
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, occluder_ssbo);
    gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0,
                     static_cast<GLsizeiptr>(occluder_count * sizeof(glm::vec4)), occluders.data());
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }
}

void Renderer::Impl::draw_scene() {
  if (instance_count > 0) {
    if (mesh_closed) {
      gl.Enable(GL_CULL_FACE);
    } else {
      gl.Disable(GL_CULL_FACE);  // open meshes are seen from both sides
    }
    gl.BindVertexArray(mesh_vao);
    gl.DrawElementsInstanced(GL_TRIANGLES, mesh_index_count, GL_UNSIGNED_INT, nullptr,
                             instance_count);
  }
  gl.Enable(GL_CULL_FACE);
  gl.BindVertexArray(room_vao);
  gl.DrawElementsInstanced(GL_TRIANGLES, room_index_count, GL_UNSIGNED_INT, nullptr, 1);
}

void Renderer::Impl::set_lit_state(const ShadowMark& mark) {
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.Viewport(0, 0, width, height);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_EQUAL);
  gl.DepthMask(GL_FALSE);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  gl.Enable(GL_BLEND);
  gl.BlendEquation(GL_FUNC_ADD);
  gl.BlendFunc(GL_ONE, GL_ONE);
  gl.CullFace(GL_BACK);
  gl.FrontFace(GL_CCW);
  gl.StencilMask(0);
  if (mark.kind == ShadowMarkKind::kStencil) {
    gl.Enable(GL_STENCIL_TEST);
    gl.StencilFunc(GL_EQUAL, 0, 0xff);
    gl.StencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  } else {
    gl.Disable(GL_STENCIL_TEST);
  }
  if (mark.kind == ShadowMarkKind::kDistanceMap) {
    lit = &lit_distance;
    gl.UseProgram(lit->program);
    lit->distance.set(gl, *mark.views);
    gl.Uniform1f(lit->shadow_bias, mark.bias);
  } else {
    lit = &lit_plain;
    gl.UseProgram(lit->program);
  }
  // The groupings' inputs (a shadow technique may have rebound units and buffers).
  if (shading) shading->bind();
  if (occluder_ssbo) gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, occluder_ssbo);
}

void Renderer::Impl::full_screen_state() {
  gl.Disable(GL_DEPTH_TEST);
  gl.DepthMask(GL_FALSE);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(empty_vao);
}

void Renderer::Impl::render(std::int64_t frame, FrameStats& stats) {
  reset_stats(frame, stats);
  gl.Finish();
  const Clock::time_point frame_start = Clock::now();
  const CameraState camera = begin_frame(frame);
  const glm::mat4 view_proj = camera.projection * camera.view;
  ambient_pass(camera, stats);
  PassClock clock{gl, options.time_passes, frame_start};
  stats.ambient_ms = clock.lap();

  const ShadowFrame shadow_frame{frame, &camera, std::span<const PointLight>(lights)};
  if (technique != nullptr) {
    technique->prepare_frame(shadow_frame);
    check("shadow prepare");
    stats.prepare_ms = clock.lap();
  }
  const std::size_t shaded = light_passes(shadow_frame, camera, stats, clock);
  if (reflection) reflection_pass(stats, clock);
  if (extra_draw) extra_pass(view_proj, camera, stats, clock);
  if (post) post_pass(frame, camera, view_proj, stats, clock);
  gl.Finish();
  stats.frame_ms = ms_between(frame_start, Clock::now());
  read_counters(shaded, stats);
  gl.BindVertexArray(0);
  gl.UseProgram(0);
}

// The frame's times and counters zeroed, its groupings' resources copied in.
void Renderer::Impl::reset_stats(std::int64_t frame, FrameStats& stats) {
  const std::size_t n = lights.size();
  if (stats.light_lit_ms.size() != n) {
    stats.light_lit_ms.assign(n, 0.0);
    stats.light_shadow_ms.assign(n, 0.0);
    stats.light_fragments.assign(n, 0);
  }
  stats.frame = frame;
  stats.counters = FrameCounters{};
  stats.ambient_ms = stats.shadow_ms = stats.lighting_ms = stats.prepare_ms = 0;
  stats.reflection_ms = stats.post_ms = stats.extras_ms = 0;
  stats.groupings = resources;
  if (plan.illumination == 0) {
    std::fill(stats.light_lit_ms.begin(), stats.light_lit_ms.end(), 0.0);
    std::fill(stats.light_shadow_ms.begin(), stats.light_shadow_ms.end(), 0.0);
    std::fill(stats.light_fragments.begin(), stats.light_fragments.end(), 0);
  }
}

// This frame's camera and lights, the lights uploaded, the frame block bound.
CameraState Renderer::Impl::begin_frame(std::int64_t frame) {
  // Per-frame data: camera and lights (no allocation: `lights` is sized once).
  const CameraState camera =
      overrides != nullptr && overrides->has_camera ? overrides->camera : script.camera(frame);
  script.lights(frame, lights);
  if (overrides != nullptr) {
    for (std::size_t i = 0; i < overrides->light_pinned.size() && i < lights.size(); ++i) {
      if (overrides->light_pinned[i] != 0) lights[i].position = overrides->light_positions[i];
    }
  }
  if (plan.shading >= 0 && options.shading.light_intensity != 1.0f) {
    for (PointLight& l : lights) l.color *= options.shading.light_intensity;
  }
  upload_lights();
  FrameBlock block{};
  const glm::mat4 view_proj = camera.projection * camera.view;
  std::memcpy(block.view_proj, glm::value_ptr(view_proj), sizeof block.view_proj);
  block.eye[0] = camera.position.x;
  block.eye[1] = camera.position.y;
  block.eye[2] = camera.position.z;
  block.eye[3] = 1.0f;
  gl.BindBuffer(GL_UNIFORM_BUFFER, frame_ubo);
  gl.BufferSubData(GL_UNIFORM_BUFFER, 0, sizeof block, &block);
  gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, frame_ubo);
  return camera;
}

// Clear and the depth/ambient pass (ambient occlusion after it with shading high).
void Renderer::Impl::ambient_pass(const CameraState& camera, FrameStats& stats) {
  // Clear and the depth/ambient pass.
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.Viewport(0, 0, width, height);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_SCISSOR_TEST);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.DepthMask(GL_TRUE);
  gl.StencilMask(0xff);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.CullFace(GL_BACK);
  gl.FrontFace(GL_CCW);
  gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl.ClearDepth(1.0);
  gl.ClearStencil(0);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  gl.UseProgram(ambient_program);
  if (shading) shading->bind();
  gl.BeginQuery(GL_SAMPLES_PASSED, queries[0]);
  draw_scene();
  gl.EndQuery(GL_SAMPLES_PASSED);
  stats.counters.draw_calls += pass_draws;
  stats.counters.triangles += pass_triangles;
  stats.groupings.passes += plan.any() ? 1 : 0;
  if (plan.scene_ssao()) {
    // Shading high: ambient occlusion darkens the base pass before the lights add.
    ssao->run(camera.projection, kSsaoRadius, kSsaoStrength);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, width, height);
    full_screen_state();
    gl.Enable(GL_BLEND);
    gl.BlendEquation(GL_FUNC_ADD);
    gl.BlendFunc(GL_DST_COLOR, GL_ZERO);
    gl.UseProgram(multiply_program);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, ssao->texture());
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.Disable(GL_BLEND);
    gl.Enable(GL_DEPTH_TEST);
    gl.Enable(GL_CULL_FACE);
    stats.groupings.passes += 2;
  }
  check("ambient");
}

// Each shaded light's shadow step and additive pass; returns how many lights were shaded.
std::size_t Renderer::Impl::light_passes(const ShadowFrame& shadow_frame, const CameraState& camera,
                                         FrameStats& stats, PassClock& clock) {
  const std::size_t n = lights.size();
  // The additive passes, one per light, each after its shadow step.
  const ShadowMark no_shadow{};
  if (technique == nullptr) set_lit_state(no_shadow);
  // Illumination low: only the most important lights at the focus (the camera's target).
  std::size_t shaded = n;
  if (plan.illumination == 0) {
    shaded = static_cast<std::size_t>(select_important_lights(
        lights, camera.target, options.illumination.low_max_lights, selected));
  }
  stats.groupings.lights_shaded = plan.any() ? static_cast<int>(shaded) : 0;
  for (std::size_t k = 0; k < shaded; ++k) {
    const std::size_t i = plan.illumination == 0 ? static_cast<std::size_t>(selected[k]) : k;
    if (technique != nullptr) {
      // The entry state of the contract (shadow_technique.h).
      gl.DepthFunc(GL_LESS);
      gl.DepthMask(GL_FALSE);
      gl.Disable(GL_BLEND);
      gl.Disable(GL_STENCIL_TEST);
      gl.Enable(GL_CULL_FACE);
      gl.CullFace(GL_BACK);
      const ShadowMark shadow_mark = technique->mark_shadow(static_cast<int>(i), shadow_frame);
      check("shadow");
      stats.light_shadow_ms[i] = clock.lap();
      stats.shadow_ms += stats.light_shadow_ms[i];
      set_lit_state(shadow_mark);
    }
    const PointLight& light = lights[i];
    gl.Uniform3fv(lit->light_position, 1, glm::value_ptr(light.position));
    gl.Uniform3fv(lit->light_color, 1, glm::value_ptr(light.color));
    gl.Uniform1f(lit->light_range, light.range);
    if (lit->light_baked >= 0) gl.Uniform1i(lit->light_baked, light.dynamic ? 0 : 1);
    gl.BeginQuery(GL_SAMPLES_PASSED, queries[1 + i]);
    draw_scene();
    gl.EndQuery(GL_SAMPLES_PASSED);
    stats.counters.draw_calls += pass_draws;
    stats.counters.triangles += pass_triangles;
    check("light");
    stats.light_lit_ms[i] = clock.lap();
    stats.lighting_ms += stats.light_lit_ms[i];
  }
  stats.groupings.passes += plan.any() ? static_cast<int>(shaded) : 0;
  return shaded;
}

// The cube map for this frame, then the reflective sphere into the scene target.
void Renderer::Impl::reflection_pass(FrameStats& stats, PassClock& clock) {
  // The cube map for this frame, then the reflective sphere into the scene target.
  reflection->update(lights);
  const int faces = reflection->faces_rendered_gpu();
  stats.groupings.cube_faces_rendered_gpu = faces;
  stats.groupings.cube_faces_uploaded = reflection->faces_uploaded();
  stats.counters.draw_calls += faces * pass_draws + 1;
  stats.counters.triangles += faces * pass_triangles;
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.Viewport(0, 0, width, height);
  gl.Disable(GL_STENCIL_TEST);
  reflection->draw_sphere(frame_ubo);
  stats.groupings.passes += faces + 1;
  check("reflection");
  stats.reflection_ms = clock.lap();
}

void Renderer::Impl::extra_pass(const glm::mat4& view_proj, const CameraState& camera,
                                FrameStats& stats, PassClock& clock) {
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.Viewport(0, 0, width, height);
  gl.Disable(GL_STENCIL_TEST);
  extra_draw(
      Renderer::ExtraDrawContext{fbo, view_proj, camera.position, width, height, &stats.counters});
  check("extra draw");
  stats.extras_ms = clock.lap();
}

void Renderer::Impl::post_pass(std::int64_t frame, const CameraState& camera,
                               const glm::mat4& view_proj, FrameStats& stats, PassClock& clock) {
  const std::size_t n = lights.size();
  PostFrame pf;
  pf.view_proj = view_proj;
  const CameraState previous = script.camera(frame > 0 ? frame - 1 : 0);
  pf.prev_view_proj = previous.projection * previous.view;
  pf.projection = camera.projection;
  pf.near_plane = camera.near_plane;
  pf.far_plane = camera.far_plane;
  pf.focus_distance = glm::length(camera.target - camera.position);
  pf.light_count = lights_ssbo != 0 ? static_cast<int>(n) : 0;
  if (lights_ssbo) gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, lights_ssbo);
  gl.Disable(GL_BLEND);
  stats.groupings.passes += post->run(pf);
  check("post");
  stats.post_ms = clock.lap();
}

// The fragments each pass drew (its occlusion query) and the shadow technique's work.
void Renderer::Impl::read_counters(std::size_t shaded, FrameStats& stats) {
  GLuint64 samples = 0;
  gl.GetQueryObjectui64v(queries[0], GL_QUERY_RESULT, &samples);
  stats.counters.fragments_ambient = static_cast<std::int64_t>(samples);
  for (std::size_t k = 0; k < shaded; ++k) {
    const std::size_t i = plan.illumination == 0 ? static_cast<std::size_t>(selected[k]) : k;
    gl.GetQueryObjectui64v(queries[1 + i], GL_QUERY_RESULT, &samples);
    stats.light_fragments[i] = static_cast<std::int64_t>(samples);
    stats.counters.fragments_lighting += stats.light_fragments[i];
  }
  stats.counters.fragments = stats.counters.fragments_ambient + stats.counters.fragments_lighting;
  if (technique != nullptr) {
    const ShadowCounters sc = technique->counters();
    stats.counters.draw_calls += sc.draw_calls;
    stats.counters.shadow_draw_calls = sc.draw_calls;
    stats.counters.triangles += sc.triangles;
    stats.counters.silhouette_edges = sc.silhouette_edges;
    stats.counters.shadow_volume_triangles = sc.shadow_volume_triangles;
  }
}

std::vector<float> Renderer::Impl::read_floats(GLuint target) {
  std::vector<float> raw(static_cast<std::size_t>(width) * height * 4);
  gl.BindFramebuffer(GL_FRAMEBUFFER, target);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, raw.data());
  std::vector<float> out(raw.size());
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height; ++y) {
    std::memcpy(out.data() + static_cast<std::size_t>(y) * row,
                raw.data() + static_cast<std::size_t>(height - 1 - y) * row, row * sizeof(float));
  }
  return out;
}

Image Renderer::Impl::read() {
  const GLuint target = post ? post->output_fbo() : fbo;
  if (post && post->float_output()) {
    const std::vector<float> f = read_floats(target);
    Image image;
    image.width = width;
    image.height = height;
    image.rgba.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      const float v = std::isfinite(f[i]) ? std::clamp(f[i], 0.0f, 1.0f) : 0.0f;
      image.rgba[i] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
    }
    return image;
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, target);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.resize(readback.size());
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height; ++y) {  // GL's first row is the bottom one
    std::memcpy(image.rgba.data() + static_cast<std::size_t>(y) * row,
                readback.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
  }
  return image;
}

}  // namespace frameplan::render
