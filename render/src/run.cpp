#include "frameplan/render/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "frameplan/render/mesh.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/shadows/factory.h"

namespace frameplan::render {

std::string RunOptions::validate() const {
  if (frames < 1) return "frames must be at least 1, got " + std::to_string(frames);
  if (warmup < 0) return "warm-up frames must be 0 or more, got " + std::to_string(warmup);
  return "ok";
}

Statistic median_and_mad(std::vector<double> values) {
  Statistic s;
  if (values.empty()) return s;
  auto median_of = [](std::vector<double>& v) {
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
    double m = v[mid];
    if (v.size() % 2 == 0) {
      m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
    }
    return m;
  };
  s.median = median_of(values);
  for (double& v : values) v = std::fabs(v - s.median);
  s.mad = median_of(values);
  return s;
}

RunSummary run_scene(const scene::SceneSpec& spec, const RunOptions& options) {
  const std::string why = options.validate();
  if (why != "ok") throw std::invalid_argument("run options: " + why);
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> platform = create_platform(options.platform);
  RendererOptions renderer_options;
  renderer_options.time_passes = options.time_passes;
  renderer_options.check_errors = options.check_errors;
  // The technique's GL objects go before the platform: it is declared after it and
  // before the renderer, whose destructor leaves the context current.
  std::unique_ptr<ShadowTechnique> technique;
  RunSummary summary;
  const auto shadows = spec.effects.find(scene::Subsystem::kShadows);
  if (shadows != spec.effects.end()) {
    if (shadows->second.automatic) {
      summary.shadow_note =
          "the spec asks for shadows: auto; run does not select (frameplan select does), so "
          "this run renders without shadows";
    } else {
      technique = make_shadow_technique(shadows->second.variant,
                                        shadow_settings_for(shadows->second.variant, spec));
      if (technique != nullptr) summary.shadow_technique = std::string(technique->variant_id());
    }
  }
  Renderer renderer(*platform, spec, mesh, renderer_options);
  renderer.set_shadow_technique(technique.get());
  std::unique_ptr<FrameSimulation> simulation;
  const bool simulated = spec.calls_for(scene::Subsystem::kPhysics) || spec.calls_for(scene::Subsystem::kParticles);
  if (simulated && options.simulation) {
    simulation = options.simulation(*platform, spec, renderer);
    summary.physics_variant = simulation->physics_variant();
    summary.particles_variant = simulation->particles_variant();
  } else if (simulated) {
    summary.simulation_note = "the spec calls for physics or particles, and this run was given no simulation: "
                              "drawn without them";
  }

  summary.platform = std::string(platform_name(options.platform));
  summary.gl_renderer = platform->renderer();
  summary.gl_version = platform->version();
  summary.mesh = spec.mesh;
  summary.width = spec.width;
  summary.height = spec.height;
  summary.lights = spec.lights();
  summary.objects = spec.objects;
  summary.mesh_triangles = mesh.triangle_count();
  summary.frames = options.frames;
  summary.warmup = options.warmup;
  summary.time_passes = options.time_passes;

  FrameStats stats;
  std::vector<double> physics, particles, particles_draw, rebuild;
  using Clock = std::chrono::steady_clock;
  // One frame: the simulations' step, then (where physics moved the casters) the shadow
  // technique rebuilt over them, then the drawing; returns the whole frame's time.
  const auto frame = [&](std::int64_t i, bool timed) {
    double step_ms = 0, rebuild_ms = 0;
    if (simulation != nullptr) {
      const SimulationStep st = simulation->step(i, renderer);
      step_ms = st.physics_ms + st.particles_ms;
      if (st.objects_moved && technique != nullptr) {
        const auto t0 = Clock::now();
        renderer.set_shadow_technique(nullptr);
        technique = make_shadow_technique(shadows->second.variant, shadow_settings_for(shadows->second.variant, spec));
        renderer.set_shadow_technique(technique.get());
        rebuild_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      }
      summary.last_step = st;
      if (timed) {
        physics.push_back(st.physics_ms);
        particles.push_back(st.particles_ms);
        rebuild.push_back(rebuild_ms);
      }
    }
    renderer.render_frame(i, stats);
    if (simulation != nullptr && timed) particles_draw.push_back(stats.extras_ms);
    return step_ms + rebuild_ms + stats.frame_ms;
  };
  for (int i = 0; i < options.warmup; ++i) frame(i, false);
  std::vector<double> ambient, shadow, lighting, reflection, post;
  reflection.reserve(static_cast<std::size_t>(options.frames));
  post.reserve(static_cast<std::size_t>(options.frames));
  summary.frame_times_ms.reserve(static_cast<std::size_t>(options.frames));
  ambient.reserve(static_cast<std::size_t>(options.frames));
  shadow.reserve(static_cast<std::size_t>(options.frames));
  lighting.reserve(static_cast<std::size_t>(options.frames));
  for (int i = 0; i < options.frames; ++i) {
    summary.frame_times_ms.push_back(frame(options.warmup + i, true));
    ambient.push_back(stats.ambient_ms);
    shadow.push_back(stats.shadow_ms);
    lighting.push_back(stats.lighting_ms);
    reflection.push_back(stats.reflection_ms);
    post.push_back(stats.post_ms);
  }
  summary.frame_ms = median_and_mad(summary.frame_times_ms);
  summary.ambient_ms = median_and_mad(ambient);
  summary.shadow_ms = median_and_mad(shadow);
  summary.lighting_ms = median_and_mad(lighting);
  summary.reflection_ms = median_and_mad(reflection);
  summary.post_ms = median_and_mad(post);
  summary.physics_ms = median_and_mad(physics);
  summary.particles_ms = median_and_mad(particles);
  summary.particles_draw_ms = median_and_mad(particles_draw);
  summary.shadow_rebuild_ms = median_and_mad(rebuild);
  if (simulation != nullptr) summary.particles_drawn = simulation->particles_drawn();
  summary.fps = summary.frame_ms.median > 0 ? 1000.0 / summary.frame_ms.median : 0.0;
  summary.counters = stats.counters;
  summary.groupings = stats.groupings;
  if (options.keep_image) summary.image = renderer.read_image();
  return summary;
}

}  // namespace frameplan::render
