#include "frameplan/measure/frame_harness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "frameplan/measure/host_probe.h"
#include "frameplan/measure/system_monitor.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shadows/factory.h"

namespace frameplan::measure {
namespace {

// The process's CPU time, user + system, all threads (system_monitor.h).
double cpu_seconds() { return read_cpu_clock().process_cpu_s; }

}  // namespace

std::int64_t sampled_frame(int j) {
  // The golden-ratio (Kronecker) sequence: in every prefix of n frames the largest gap is
  // within 2x of an even spacing of 240 / n frames, and the first 120 are all distinct.
  constexpr double kInverseGolden = 0.61803398874989484820;
  const double u = static_cast<double>(j) * kInverseGolden;
  const double phase = u - std::floor(u);
  return static_cast<std::int64_t>(phase * render::kCameraSwingPeriodFrames);
}

std::unique_ptr<render::ShadowTechnique> shadow_technique_for(const scene::SceneSpec& spec) {
  std::unique_ptr<render::ShadowTechnique> technique;
  for (const auto& [s, choice] : spec.effects) {
    const std::string name = scene::qualified_name(s, choice.automatic ? "auto" : choice.variant);
    if (choice.automatic) {
      throw std::invalid_argument(name + ": the harness measures fixed variants; `auto` is the selector's to resolve");
    }
    switch (s) {
      case scene::Subsystem::kShadows:
        // Throws for unknown ids and for a map size the variant has no use for.
        technique = render::make_shadow_technique(choice.variant,
                                                  render::shadow_settings_for(choice.variant, spec));
        break;
      case scene::Subsystem::kShading:
      case scene::Subsystem::kIllumination:
      case scene::Subsystem::kReflection:
      case scene::Subsystem::kPost:
        break;  // the renderer builds the grouping's stage from the spec itself
      default:
        throw std::invalid_argument(name + ": simulated, not drawn: the frame harness renders frames "
                                           "(physics and particles are measured by sim_harness.h)");
    }
  }
  return technique;
}

namespace {

// One instance of a configuration: a context, the technique and the renderer in it.
// Destroyed renderer first (it makes its context current), then the technique with the
// context current, then the context.
struct Instance {
  std::unique_ptr<render::Platform> platform;
  std::unique_ptr<render::ShadowTechnique> technique;
  std::unique_ptr<render::Renderer> renderer;
  std::vector<double> times;

  Instance(const scene::SceneSpec& spec, const render::Mesh& mesh, const HarnessOptions& options)
      : platform(render::create_platform(options.platform)), technique(shadow_technique_for(spec)) {
    render::RendererOptions ro;
    ro.time_passes = options.time_passes;
    renderer = std::make_unique<render::Renderer>(*platform, spec, mesh, ro);
    renderer->set_shadow_technique(technique.get());
  }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  ~Instance() {
    renderer.reset();
    if (technique) {
      platform->make_current();
      technique.reset();
    }
  }
};

}  // namespace

ConfigMeasurement measure_configuration(const scene::SceneSpec& spec,
                                        const HarnessOptions& options) {
  if (const std::string problem = options.repetition.validate(); !problem.empty()) {
    throw std::invalid_argument("repetition: " + problem);
  }
  const RepetitionPolicy& rep = options.repetition;
  const render::Mesh mesh = render::load_mesh(spec.mesh);
  const int k_count = rep.instances;
  std::vector<std::unique_ptr<Instance>> instances;
  render::FrameStats stats;
  for (int k = 0; k < k_count; ++k) {
    instances.push_back(std::make_unique<Instance>(spec, mesh, options));
  }

  ConfigMeasurement out;
  std::optional<FastestCpuPin> pin;
  if (options.pin_fastest_cpu) {
    pin.emplace();
    out.pinned_cpu = pin->cpu();
    out.cpu_probes = pin->probes();
  }
  for (auto& in : instances) {  // warmed up on the CPU they are measured on
    in->platform->make_current();
    for (std::int64_t f = 0; f < rep.warmup_frames; ++f) in->renderer->render_frame(f, stats);
  }
  out.gl_renderer = instances.front()->platform->renderer();
  out.gl_version = instances.front()->platform->version();
  const double cores = usable_cores();  // the CPUs this process may run on (pinning)
  out.frames.reserve(static_cast<std::size_t>(rep.max_frames));
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(rep.max_frames));
  int turn = 0;  // the instance whose frame comes next
  while (static_cast<int>(out.frames.size()) < rep.max_frames) {
    const int batch =
        std::min(rep.min_frames, rep.max_frames - static_cast<int>(out.frames.size()));
    for (int i = 0; i < batch; ++i) {
      Instance& in = *instances[static_cast<std::size_t>(turn)];
      if (k_count > 1) in.platform->make_current();
      const double cpu0 = cpu_seconds();
      const auto wall0 = std::chrono::steady_clock::now();
      const std::int64_t frame = sampled_frame(static_cast<int>(out.frames.size()));
      in.renderer->render_frame(frame, stats);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double cpu = cpu_seconds() - cpu0;
      FrameSample s;
      s.host_probe_ms = host_probe_ms();  // outside the frame's timing and its CPU time
      s.cpu = current_cpu();
      s.frame_ms = stats.frame_ms;
      s.ambient_ms = stats.ambient_ms;
      s.shadow_ms = stats.shadow_ms;
      s.lighting_ms = stats.lighting_ms;
      s.prepare_ms = stats.prepare_ms;
      s.reflection_ms = stats.reflection_ms;
      s.post_ms = stats.post_ms;
      s.cpu_utilisation = wall > 0 ? std::min(1.0, cpu / (wall * cores)) : 0;
      s.instance = turn;
      s.frame_index = frame;
      s.counters = stats.counters;
      out.frames.push_back(s);
      times.push_back(s.frame_ms);
      in.times.push_back(s.frame_ms);
      turn = (turn + 1) % k_count;
    }
    out.frame_ms = summarize(times);
    if (out.frame_ms.coverage >= 0.95 &&
        out.frame_ms.relative_half_width() <= rep.target_relative_ci) {
      out.converged = true;
      break;
    }
  }
  out.noisy = out.frame_ms.relative_half_width() > rep.noisy_relative_ci;
  std::vector<double> probes;
  probes.reserve(out.frames.size());
  for (const FrameSample& s : out.frames) probes.push_back(s.host_probe_ms);
  out.host_probe_ms = summarize(probes);
  for (const auto& in : instances) {
    out.instance_medians.push_back(in->times.empty() ? 0.0 : summarize(in->times).median);
  }
  if (k_count > 1 && out.frame_ms.median > 0) {
    const auto [lo, hi] = std::minmax_element(out.instance_medians.begin(), out.instance_medians.end());
    out.instance_spread = (*hi - *lo) / out.frame_ms.median;
    if (out.instance_spread > 2 * rep.noisy_relative_ci) out.noisy = true;
  }
  double sum = 0;
  out.cpu_utilisation_min = 1;
  for (const FrameSample& s : out.frames) {
    out.cpu_utilisation_min = std::min(out.cpu_utilisation_min, s.cpu_utilisation);
    out.cpu_utilisation_max = std::max(out.cpu_utilisation_max, s.cpu_utilisation);
    sum += s.cpu_utilisation;
  }
  out.cpu_utilisation_avg = out.frames.empty() ? 0 : sum / static_cast<double>(out.frames.size());
  return out;
}

}  // namespace frameplan::measure
