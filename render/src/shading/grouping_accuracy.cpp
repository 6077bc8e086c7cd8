#include "frameplan/render/shading/grouping_accuracy.h"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "frameplan/render/image_metrics.h"
#include "frameplan/render/mesh.h"
#include "frameplan/scene/catalog.h"

namespace frameplan::render {
namespace {

struct Measured {
  Image image;
  Statistic frame_ms;
};

Measured render_grouping(Platform& platform, const Mesh& mesh, scene::SceneSpec spec,
                         scene::Subsystem subsystem, const std::string& variant,
                         const GroupingAccuracyOptions& options) {
  spec.effects[subsystem] = scene::EffectChoice{false, variant};
  RendererOptions renderer_options = options.renderer;
  renderer_options.time_passes = false;
  renderer_options.check_errors = false;
  Measured m;
  Renderer renderer(platform, spec, mesh, renderer_options);
  FrameStats stats;
  renderer.render_frame(options.frame, stats);
  m.image = renderer.read_image();
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(options.timed_frames));
  for (int i = 0; i < options.timed_frames; ++i) {
    renderer.render_frame(options.frame + 1 + i, stats);
    times.push_back(stats.frame_ms);
  }
  m.frame_ms = median_and_mad(times);
  return m;
}

}  // namespace

std::vector<GroupingAccuracy> measure_grouping_accuracy(const scene::SceneSpec& spec,
                                                        scene::Subsystem subsystem,
                                                        const std::vector<std::string>& variants,
                                                        const GroupingAccuracyOptions& options) {
  if (subsystem != scene::Subsystem::kShading && subsystem != scene::Subsystem::kIllumination &&
      subsystem != scene::Subsystem::kReflection && subsystem != scene::Subsystem::kPost) {
    throw std::invalid_argument("grouping accuracy: subsystem " +
                                std::string(scene::subsystem_name(subsystem)) +
                                " is not shading, illumination, reflection or post");
  }
  if (options.frame < 0) throw std::invalid_argument("grouping accuracy: frame must be >= 0");
  if (options.timed_frames < 1) {
    throw std::invalid_argument("grouping accuracy: timed frames must be >= 1");
  }
  const auto all = scene::levels(subsystem);
  std::vector<std::string> wanted = variants;
  if (wanted.empty()) {
    for (std::string_view v : all) wanted.emplace_back(v);
  }
  for (const std::string& v : wanted) {
    if (!scene::is_variant(subsystem, v)) {
      throw std::invalid_argument("grouping accuracy: " + std::string(scene::subsystem_name(subsystem)) +
                                  " has no grouping '" + v + "'");
    }
  }
  std::sort(wanted.begin(), wanted.end(), [&](const std::string& a, const std::string& b) {
    return *scene::quality_rank(subsystem, a) < *scene::quality_rank(subsystem, b);
  });
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  const std::string highest(all.back());

  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> platform = create_platform(options.platform);
  const Measured reference = render_grouping(*platform, mesh, spec, subsystem, highest, options);
  std::vector<GroupingAccuracy> out;
  for (const std::string& v : wanted) {
    GroupingAccuracy a;
    a.variant = v;
    a.reference = v == highest;
    const Measured m = a.reference ? reference : render_grouping(*platform, mesh, spec, subsystem, v, options);
    a.psnr_db = psnr(m.image, reference.image);
    a.ssim = ssim(m.image, reference.image);
    a.frame_ms = m.frame_ms;
    a.fps = m.frame_ms.median > 0 ? 1000.0 / m.frame_ms.median : 0.0;
    out.push_back(a);
  }
  return out;
}

}  // namespace frameplan::render
