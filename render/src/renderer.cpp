#include "renderer_impl.h"

namespace frameplan::render {

Renderer::Renderer(Platform& platform, const scene::SceneSpec& spec, const Mesh& mesh,
                   const RendererOptions& options)
    : impl_(std::make_unique<Impl>(platform, spec, mesh, options)) {}

Renderer::~Renderer() = default;

void Renderer::set_frame_overrides(const FrameOverrides* overrides) {
  if (overrides != nullptr) {
    const std::size_t n = impl_->lights.size();
    const std::size_t pinned = overrides->light_pinned.size();
    if ((pinned != 0 && pinned != n) || overrides->light_positions.size() != pinned) {
      throw std::invalid_argument(
          "Renderer::set_frame_overrides: light_pinned and light_positions must be "
          "empty or hold one entry per light (" +
          std::to_string(n) + ")");
    }
  }
  impl_->overrides = overrides;
}

void Renderer::set_shadow_technique(ShadowTechnique* technique) {
  impl_->technique = technique;
  if (technique != nullptr) technique->setup(impl_->shadow_setup());
}

void Renderer::set_object_transforms(std::span<const glm::mat4> world_from_object) {
  impl_->platform.make_current();
  impl_->move_objects(world_from_object);
}

void Renderer::set_extra_draw(std::function<void(const ExtraDrawContext&)> draw) {
  impl_->extra_draw = std::move(draw);
}

void Renderer::render_frame(std::int64_t frame, FrameStats& stats) { impl_->render(frame, stats); }

FrameStats Renderer::render_frame(std::int64_t frame) {
  FrameStats stats;
  impl_->render(frame, stats);
  return stats;
}

Image Renderer::read_image() { return impl_->read(); }

std::vector<float> Renderer::read_float_output() {
  if (!impl_->post || !impl_->post->float_output()) {
    throw std::logic_error(
        "Renderer::read_float_output needs shading very_high with ShadingSettings::float_output");
  }
  return impl_->read_floats(impl_->post->output_fbo());
}

std::vector<float> Renderer::read_scene_float() { return impl_->read_floats(impl_->fbo); }
const SceneScript& Renderer::script() const { return impl_->script; }
const Mesh& Renderer::mesh() const { return impl_->mesh; }
const EdgeAdjacency& Renderer::adjacency() const { return impl_->adjacency; }
int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

}  // namespace frameplan::render
