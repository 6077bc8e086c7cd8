#include "frameplan/measure/timeline_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "frameplan/measure/frame_harness.h"
#include "frameplan/measure/counters_json.h"
#include "frameplan/measure/perf_db.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/renderer.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

glm::vec3 to_glm(const scene::Vec3& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct CameraPose {
  glm::vec3 position{0.0f};
  glm::vec3 target{0.0f, 0.0f, 1.0f};
  float fov_deg = 60.0f;
};

CameraPose pose_at(const std::vector<CameraKeyframe>& path, int frame) {
  auto pose_of = [](const CameraKeyframe& k) {
    return CameraPose{to_glm(k.position), to_glm(k.target), static_cast<float>(k.fov_deg)};
  };
  if (frame <= path.front().frame) return pose_of(path.front());
  if (frame >= path.back().frame) return pose_of(path.back());
  std::size_t i = 1;
  while (path[i].frame < frame) ++i;
  const CameraKeyframe& a = path[i - 1];
  const CameraKeyframe& b = path[i];
  const float t = static_cast<float>(frame - a.frame) / static_cast<float>(b.frame - a.frame);
  const CameraPose pa = pose_of(a), pb = pose_of(b);
  return {glm::mix(pa.position, pb.position, t), glm::mix(pa.target, pb.target, t),
          pa.fov_deg + (pb.fov_deg - pa.fov_deg) * t};
}

// The same camera conventions as SceneScript::camera (near 0.05, far twice the room).
render::CameraState camera_state(const CameraPose& pose, const scene::SceneSpec& spec) {
  render::CameraState c;
  c.position = pose.position;
  c.target = pose.target;
  c.fov_deg = pose.fov_deg;
  c.near_plane = 0.05f;
  c.far_plane = 2.0f * static_cast<float>(spec.room_size);
  glm::vec3 up(0.0f, 1.0f, 0.0f);
  if (!(glm::length(c.target - c.position) > 1e-6f)) c.target = c.position + glm::vec3(0, 0, 1);
  const glm::vec3 view_dir = glm::normalize(c.target - c.position);
  if (glm::length(glm::cross(view_dir, up)) < 1e-4f) up = glm::vec3(0, 0, 1);
  c.view = glm::lookAt(c.position, c.target, up);
  const float aspect = static_cast<float>(spec.width) / static_cast<float>(spec.height);
  c.projection = glm::perspective(glm::radians(c.fov_deg), aspect, c.near_plane, c.far_plane);
  return c;
}

// Same as bench.cpp's, so both write the same machine key.
}  // namespace

TimelineRun run_timeline(const Timeline& timeline, const TimelineRunOptions& options) {
  TimelineRun out;
  if (timeline.steps.empty()) return out;
  std::unique_ptr<render::Platform> platform = render::create_platform(options.platform);
  out.gl_renderer = platform->renderer();
  out.gl_version = platform->version();
  SystemMonitor monitor({.window_frames = timeline.window_frames});
  out.cores = monitor.cores();
  out.frames.reserve(static_cast<std::size_t>(timeline.total_frames()));

  // Meshes by name: steps cannot change the mesh, but load each name once anyway.
  std::map<std::string, render::Mesh> meshes;
  std::unique_ptr<render::ShadowTechnique> technique;
  std::unique_ptr<render::Renderer> renderer;
  render::RendererOptions ro;
  ro.time_passes = options.time_passes;
  render::Renderer::FrameOverrides overrides;
  std::map<int, glm::vec3> pins;  // dynamic light index -> pinned position
  std::optional<CameraPose> camera;
  render::FrameStats stats;
  std::int64_t frame = 0;
  int segment = -1;

  auto apply_overrides = [&](const scene::SceneSpec& spec) {
    const std::size_t n = static_cast<std::size_t>(spec.lights());
    overrides.light_pinned.assign(n, 0);
    overrides.light_positions.assign(n, glm::vec3(0.0f));
    for (const auto& [k, p] : pins) {
      const std::size_t i = static_cast<std::size_t>(spec.static_lights + k);
      overrides.light_pinned[i] = 1;
      overrides.light_positions[i] = p;
    }
    overrides.has_camera = camera.has_value();
    if (camera) overrides.camera = camera_state(*camera, spec);
  };

  for (std::size_t si = 0; si < timeline.steps.size(); ++si) {
    const TimelineStep& step = timeline.steps[si];
    const scene::SceneSpec& spec = step.spec;
    if (!renderer || is_structural(step.change)) {
      const Clock::time_point t0 = Clock::now();
      renderer.reset();  // before its technique: the renderer holds a pointer to it
      technique.reset();
      try {
        technique = shadow_technique_for(spec);
      } catch (const std::invalid_argument& e) {
        throw scene::SpecError(timeline.file, step.json_path, e.what());
      }
      auto mesh = meshes.find(spec.mesh);
      if (mesh == meshes.end()) mesh = meshes.emplace(spec.mesh, render::load_mesh(spec.mesh)).first;
      renderer = std::make_unique<render::Renderer>(*platform, spec, mesh->second, ro);
      renderer->set_shadow_technique(technique.get());
      for (auto it = pins.begin(); it != pins.end();) {
        it = it->first >= spec.dynamic_lights ? pins.erase(it) : std::next(it);
      }
      apply_overrides(spec);
      renderer->set_frame_overrides(&overrides);
      for (int w = 0; w < timeline.warmup_frames; ++w) renderer->render_frame(frame, stats);
      out.rebuild_ms += ms_since(t0);
      ++out.rebuilds;
      ++segment;
      monitor.reset_window();
    }

    // A light move starts from where the light is at the step's first frame.
    glm::vec3 move_from{0.0f};
    const int move_light = spec.static_lights + step.light_move.dynamic_index;
    if (step.change == TimelineChange::kMoveLight) {
      std::vector<render::PointLight> now(static_cast<std::size_t>(spec.lights()));
      renderer->script().lights(frame, now);
      const auto pin = pins.find(step.light_move.dynamic_index);
      move_from = pin != pins.end() ? pin->second : now[static_cast<std::size_t>(move_light)].position;
    }

    for (int f = 0; f < step.frames; ++f, ++frame) {
      if (step.change == TimelineChange::kMoveLight) {
        const float t = step.frames > 1 ? static_cast<float>(f) / static_cast<float>(step.frames - 1) : 1.0f;
        pins[step.light_move.dynamic_index] = glm::mix(move_from, to_glm(step.light_move.to), t);
      }
      if (step.change == TimelineChange::kCameraPath) camera = pose_at(step.camera_path, f);
      apply_overrides(spec);

      monitor.begin();
      renderer->render_frame(frame, stats);
      const IntervalLoad load = monitor.end();

      TimelineFrame s;
      s.frame = frame;
      s.step = static_cast<int>(si);
      s.segment = segment;
      s.lights = static_cast<int>(stats.light_fragments.size());
      s.dynamic_lights = spec.dynamic_lights;
      s.objects = static_cast<int>(renderer->script().objects().size());
      s.frame_ms = stats.frame_ms;
      s.ambient_ms = stats.ambient_ms;
      s.prepare_ms = stats.prepare_ms;
      s.shadow_ms = stats.shadow_ms;
      s.lighting_ms = stats.lighting_ms;
      s.reflection_ms = stats.reflection_ms;
      s.post_ms = stats.post_ms;
      s.gpu_busy_ms = load.thread_wait_ms;
      s.gpu_threads_cpu_ms = load.other_threads_cpu_ms;
      s.submit_cpu_ms = load.thread_cpu_ms;
      s.cpu_percent = load.cpu_percent;
      s.cpu_window = monitor.window();
      s.involuntary_switches = load.thread_involuntary_switches;
      s.counters = stats.counters;
      const glm::vec3 eye = overrides.has_camera ? overrides.camera.position : renderer->script().camera(frame).position;
      s.camera_position = {eye.x, eye.y, eye.z};
      out.frames.push_back(s);
    }
  }
  renderer->set_frame_overrides(nullptr);
  renderer.reset();
  technique.reset();
  return out;
}

std::vector<TimelineStepSummary> summarize_steps(const Timeline& timeline, const TimelineRun& run) {
  std::vector<TimelineStepSummary> out;
  for (std::size_t si = 0; si < timeline.steps.size(); ++si) {
    const TimelineStep& step = timeline.steps[si];
    TimelineStepSummary s;
    s.step = static_cast<int>(si);
    s.change = timeline_change_name(step.change);
    s.label = step.label;
    s.lights = step.spec.lights();
    s.objects = step.spec.objects;
    std::vector<double> frame_ms, busy, cpu;
    for (const TimelineFrame& f : run.frames) {
      if (f.step != s.step) continue;
      frame_ms.push_back(f.frame_ms);
      busy.push_back(f.gpu_busy_ms);
      cpu.push_back(f.cpu_percent);
    }
    s.frames = static_cast<int>(frame_ms.size());
    if (!frame_ms.empty()) {
      s.frame_ms = summarize(frame_ms);
      s.gpu_busy_ms = summarize(busy);
      s.cpu_percent_min = *std::min_element(cpu.begin(), cpu.end());
      s.cpu_percent_max = *std::max_element(cpu.begin(), cpu.end());
      double sum = 0;
      for (double c : cpu) sum += c;
      s.cpu_percent_avg = sum / static_cast<double>(cpu.size());
    }
    out.push_back(s);
  }
  return out;
}

TimelineBenchReport run_timeline_bench(const Timeline& timeline, const TimelineBenchOptions& options,
                                       std::ostream& progress) {
  const Clock::time_point start = Clock::now();
  TimelineBenchReport report;
  report.name = timeline.name;
  // Open (and so check) the database before measuring anything.
  PerfDb db = PerfDb::open(options.db_path, PerfDb::Mode::kCreate);
  progress << "timeline " << timeline.name << ": " << timeline.steps.size() << " steps, "
           << timeline.total_frames() << " frames\n";
  progress.flush();
  report.run = run_timeline(timeline, options.run);
  const TimelineRun& run = report.run;

  MachineInfo machine = probe_machine();
  machine.renderer = run.gl_renderer;
  machine.mesa_version = mesa_version_of(run.gl_version);
  const std::int64_t machine_id = db.add_machine(machine);
  RunInfo info;
  info.run_key = new_run_key();
  info.git_revision = options.git_revision;
  info.started_at = utc_now_iso8601();
  info.command_line = options.command_line;
  const std::int64_t run_id = db.add_run(machine_id, info);

  std::size_t i = 0;
  while (i < run.frames.size()) {
    const int segment = run.frames[i].segment;
    std::size_t end = i;
    while (end < run.frames.size() && run.frames[end].segment == segment) ++end;
    const int first_step = run.frames[i].step;
    const int last_step = run.frames[end - 1].step;
    const scene::SceneSpec& spec = timeline.steps[static_cast<std::size_t>(first_step)].spec;
    const scene::Features features = scene::features(spec);
    ConfigurationRow row = configuration_row("timeline=" + timeline.name + ";segment=" + std::to_string(segment) +
                                                 ";steps=" + std::to_string(first_step) + "-" + std::to_string(last_step),
                                             "timeline", features);
    row.features_json = Json{{"timeline", timeline.name},
                             {"timeline_file", timeline.file},
                             {"segment", segment},
                             {"steps", {first_step, last_step}},
                             {"spec", Json::parse(scene::to_json_text(spec))},
                             {"platform", render::platform_name(options.run.platform)},
                             {"gl_renderer", run.gl_renderer},
                             {"gl_version", run.gl_version},
                             {"cores", run.cores},
                             {"time_passes", options.run.time_passes}}
                            .dump();
    std::vector<SampleRow> samples;
    std::vector<double> frame_ms, cpu, busy;
    for (std::size_t k = i; k < end; ++k) {
      const TimelineFrame& f = run.frames[k];
      const auto& c = f.counters;
      samples.push_back({static_cast<int>(f.frame), f.frame_ms,
                         Json{{"ambient_ms", f.ambient_ms},
                              {"prepare_ms", f.prepare_ms},
                              {"shadow_ms", f.shadow_ms},
                              {"lighting_ms", f.lighting_ms},
                              {"reflection_ms", f.reflection_ms},
                              {"post_ms", f.post_ms},
                              {"gpu_busy_ms", f.gpu_busy_ms},
                              {"gpu_threads_cpu_ms", f.gpu_threads_cpu_ms},
                              {"submit_cpu_ms", f.submit_cpu_ms}}
                             .dump(),
                         counters_json(c, Json{{"lights", f.lights},
                              {"dynamic_lights", f.dynamic_lights},
                              {"objects", f.objects},
                              {"step", f.step},
                              {"cpu_percent", f.cpu_percent},
                              {"cpu_percent_window",
                               {{"min", f.cpu_window.cpu_percent_min},
                                {"max", f.cpu_window.cpu_percent_max},
                                {"avg", f.cpu_window.cpu_percent_avg},
                                {"frames", f.cpu_window.intervals}}},
                              {"involuntary_switches", f.involuntary_switches}})
                             .dump()});
      frame_ms.push_back(f.frame_ms);
      cpu.push_back(f.cpu_percent);
      busy.push_back(f.gpu_busy_ms);
    }
    const std::vector<SummaryRow> summaries = {
        {"timeline.frame_ms", summarize(frame_ms), false},
        {"timeline.cpu_percent", summarize(cpu), false},
        {"timeline.gpu_busy_ms", summarize(busy), false},
    };
    db.record_configuration(run_id, row, samples, summaries);
    ++report.configurations;
    report.samples += static_cast<std::int64_t>(samples.size());
    i = end;
  }
  report.steps = summarize_steps(timeline, run);
  report.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace frameplan::measure
