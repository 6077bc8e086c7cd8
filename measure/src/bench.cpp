#include "frameplan/measure/bench.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "frameplan/measure/counters_json.h"
#include "frameplan/measure/perf_db.h"
#include "frameplan/measure/sim_harness.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shadows/accuracy.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

using Json = nlohmann::json;

std::string duration(double seconds) {
  char buf[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  }
  return buf;
}

SummaryRow summary_of(const std::string& metric, const std::vector<double>& v, bool noisy) {
  return {metric, summarize(v), noisy};
}

// The process's CPU utilisation over the configuration's window (thesis F8).
template <typename Measurement>
Json utilisation_json(const Measurement& m) {
  return {{"min", m.cpu_utilisation_min}, {"max", m.cpu_utilisation_max}, {"avg", m.cpu_utilisation_avg}};
}

// Where the measuring thread ran: the frames on each CPU, and with --pin-fastest the CPU
// chosen and every CPU's median host probe (host_probe.h).
Json cpus_json(const ConfigMeasurement& m) {
  std::map<std::string, int> frames;
  for (const FrameSample& s : m.frames) ++frames[std::to_string(s.cpu)];
  Json probes = Json::object();
  for (const CpuProbe& p : m.cpu_probes) probes[std::to_string(p.cpu)] = p.median_ms;
  return {{"frames", frames}, {"pinned", m.pinned_cpu}, {"probe_ms", probes}};
}

// A frame configuration's rows: per frame the times and counters of the frame harness.
void frame_row(const SweepConfig& c, const ConfigMeasurement& m, const HarnessOptions& harness,
               ConfigurationRow& row, std::vector<SampleRow>& samples,
               std::vector<SummaryRow>& summaries) {
  row.features_json = Json{{"spec", Json::parse(scene::to_json_text(c.spec))},
                           {"platform", render::platform_name(harness.platform)},
                           {"gl_renderer", m.gl_renderer},
                           {"gl_version", m.gl_version},
                           {"converged", m.converged},
                           {"instances", m.instance_medians.size()},
                           {"instance_medians_ms", m.instance_medians},
                           {"instance_spread", m.instance_spread},
                           {"cpu_utilisation", utilisation_json(m)},
                           {"cpus", cpus_json(m)}}
                          .dump();
  std::vector<double> ambient, shadow, lighting, util;
  samples.reserve(m.frames.size());
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const FrameSample& s = m.frames[i];
    const auto& k = s.counters;
    samples.push_back({static_cast<int>(i), s.frame_ms,
                       Json{{"ambient_ms", s.ambient_ms},
                            {"shadow_ms", s.shadow_ms},
                            {"lighting_ms", s.lighting_ms},
                            {"prepare_ms", s.prepare_ms},
                            {"reflection_ms", s.reflection_ms},
                            {"post_ms", s.post_ms},
                            {"host_probe_ms", s.host_probe_ms}}
                           .dump(),
                       counters_json(k, Json{{"cpu_utilisation", s.cpu_utilisation},
                                               {"instance", s.instance},
                                               {"frame_index", s.frame_index}})
                           .dump()});
    ambient.push_back(s.ambient_ms);
    shadow.push_back(s.shadow_ms);
    lighting.push_back(s.lighting_ms);
    util.push_back(s.cpu_utilisation);
  }
  summaries = {
      {"frame_ms", m.frame_ms, m.noisy},          summary_of("ambient_ms", ambient, false),
      summary_of("shadow_ms", shadow, false),     summary_of("lighting_ms", lighting, false),
      summary_of("cpu_utilisation", util, false),
      {"host_probe_ms", m.host_probe_ms, false},
  };
}

// A simulation configuration's rows: per step its time (as frame_ms: the cost the
// subsystem adds to a frame at one step per frame; sim_harness.h) and its work.
void simulation_row(const SweepConfig& c, const SimMeasurement& m, ConfigurationRow& row,
                    std::vector<SampleRow>& samples, std::vector<SummaryRow>& summaries) {
  row.features_json = Json{{"spec", Json::parse(scene::to_json_text(c.spec))},
                           {"harness", "simulation"},
                           {"device", m.device},
                           {"level", m.level},
                           {"threads", m.threads},
                           {"step_s", 1.0 / c.spec.budget_fps},
                           {"converged", m.converged},
                           {"cpu_utilisation", utilisation_json(m)}}
                          .dump();
  std::vector<double> util, work;
  samples.reserve(m.steps.size());
  for (std::size_t i = 0; i < m.steps.size(); ++i) {
    const SimStep& s = m.steps[i];
    samples.push_back({static_cast<int>(i), s.step_ms, Json{{"step_ms", s.step_ms}}.dump(),
                       Json{{"work", s.work},
                            {"contacts", s.contacts},
                            {"live", s.live},
                            {"cpu_utilisation", s.cpu_utilisation}}
                           .dump()});
    util.push_back(s.cpu_utilisation);
    work.push_back(static_cast<double>(s.work));
  }
  summaries = {{"frame_ms", m.step_ms, m.noisy},
               summary_of("cpu_utilisation", util, false),
               summary_of("work", work, false),
               {"host_probe_ms", m.host_probe_ms, false}};
}

// A shadow configuration's accuracy against the ray cast (render/shadows/accuracy.h), at
// three frames a third of the camera's swing apart: per frame the IoU of every light's
// counted pixels pooled, the recall, and the worst light's IoU among lights whose
// reference shadow has at least kMinShadowPixels counted pixels. Summaries over the three
// frames, so each has a spread like the times beside it.
constexpr std::int64_t kMinShadowPixels = 200;

void shadow_accuracy_rows(const SweepConfig& c, const HarnessOptions& harness, ConfigurationRow& row,
                          std::vector<SummaryRow>& summaries, double& iou_median) {
  const auto shadows = c.spec.effects.find(scene::Subsystem::kShadows);
  if (shadows == c.spec.effects.end() || shadows->second.automatic) return;
  render::AccuracyOptions options;
  options.platform = harness.platform;
  options.timed_frames = 0;
  options.check_errors = false;
  std::vector<double> iou, recall, worst;
  Json frames = Json::array();
  for (int k = 0; k < 3; ++k) {
    options.frame = 2 + k * render::kCameraSwingPeriodFrames / 3;
    const render::ShadowAccuracy a = render::measure_shadow_accuracy(c.spec, shadows->second.variant, options);
    iou.push_back(a.shadow.iou());
    recall.push_back(a.shadow.recall());
    worst.push_back(a.min_light_iou(kMinShadowPixels));
    frames.push_back({{"frame", options.frame},
                      {"iou", a.shadow.iou()},
                      {"recall", a.shadow.recall()},
                      {"precision", a.shadow.precision()},
                      {"reference_shadowed", a.shadow.reference_shadowed()}});
  }
  Json features = Json::parse(row.features_json);
  features["accuracy"] = {{"reference", "ray cast"},
                          {"min_shadow_pixels", kMinShadowPixels},
                          {"frames", frames}};
  row.features_json = features.dump();
  summaries.push_back(summary_of("shadow_iou", iou, false));
  summaries.push_back(summary_of("shadow_recall", recall, false));
  summaries.push_back(summary_of("shadow_iou_min", worst, false));
  iou_median = summaries[summaries.size() - 3].stats.median;
}

}  // namespace

void check_sweep(const Sweep& sweep) {
  for (const SweepConfig& c : sweep.configurations) {
    if (c.map_size_path.empty()) continue;
    const auto shadows = c.spec.effects.find(scene::Subsystem::kShadows);
    const std::string exclude = "; exclude {\"variant\": \"" + c.variant + "\", \"shadow_map_size\": " +
                                std::to_string(*c.spec.shadow_map_size) + "} or sweep it in a sweep of its own";
    if (shadows == c.spec.effects.end()) {
      throw scene::SpecError(sweep.file, c.map_size_path, c.variant + " draws no shadow and has no map" + exclude);
    }
    try {
      render::shadow_settings_for(shadows->second.variant, c.spec);
    } catch (const std::invalid_argument& e) {
      throw scene::SpecError(sweep.file, c.map_size_path, e.what() + exclude);
    }
  }
}

BenchReport run_bench(const Sweep& sweep, const BenchOptions& options, std::ostream& progress) {
  check_sweep(sweep);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<SweepConfig> mine = shard_of(sweep.configurations, options.shard);
  BenchReport report;
  report.total = static_cast<int>(mine.size());

  PerfDb db = PerfDb::open(options.db_path, PerfDb::Mode::kCreate);
  // The machine as the renderer sees it: probe once with a real context.
  MachineInfo machine = probe_machine();
  {
    const auto platform = render::create_platform(options.harness.platform);
    machine.renderer = platform->renderer();
    machine.mesa_version = mesa_version_of(platform->version());
  }
  const std::int64_t machine_id = db.add_machine(machine);
  const std::string machine_key = machine.key();
  RunInfo run;
  run.run_key = new_run_key();
  run.git_revision = options.git_revision;
  run.started_at = utc_now_iso8601();
  run.command_line = options.command_line;
  const std::int64_t run_id = db.add_run(machine_id, run);

  HarnessOptions harness = options.harness;
  harness.repetition = sweep.repetition;
  // The process's first configuration ran measurably slower than its twin measured later
  // (first-use costs: shader compilation, page faults, the rasterizer threads starting).
  // One untimed pass of the first frame configuration absorbs them; nothing of it is
  // recorded.
  for (const SweepConfig& c : mine) {
    if (is_simulation_subsystem(c.subsystem)) continue;
    HarnessOptions warm = harness;
    warm.repetition.min_frames = warm.repetition.max_frames = std::min(10, warm.repetition.max_frames);
    try {
      measure_configuration(c.spec, warm);
    } catch (const std::invalid_argument&) {
      // Refused variants are reported by the loop below.
    }
    break;
  }
  int done = 0;
  double measuring_seconds = 0;
  for (const SweepConfig& c : mine) {
    ++done;
    if (options.resume && db.has_configuration(machine_key, c.key)) {
      ++report.skipped;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const scene::Features f = scene::features(c.spec);
    ConfigurationRow row = configuration_row(c.key, c.variant, f);
    std::vector<SampleRow> samples;
    std::vector<SummaryRow> summaries;
    Summary timed;
    bool noisy = false;
    double iou = -1;  // the shadow IoU's median where the sweep measures accuracy
    try {
      if (is_simulation_subsystem(c.subsystem)) {
        const SimMeasurement m = measure_simulation(c.spec, c.variant, sweep.repetition, harness.platform);
        simulation_row(c, m, row, samples, summaries);
        timed = m.step_ms;
        noisy = m.noisy;
      } else {
        const ConfigMeasurement m = measure_configuration(c.spec, harness);
        frame_row(c, m, harness, row, samples, summaries);
        timed = m.frame_ms;
        noisy = m.noisy;
        if (sweep.accuracy) shadow_accuracy_rows(c, harness, row, summaries, iou);
      }
    } catch (const std::invalid_argument& e) {
      ++report.failed;
      progress << "[" << done << "/" << report.total << "] " << c.key << ": skipped: " << e.what()
               << "\n";
      continue;
    }
    db.record_configuration(run_id, row, samples, summaries);
    ++report.measured;
    report.noisy += noisy ? 1 : 0;
    measuring_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = report.measured / std::max(measuring_seconds, 1e-9);
    const int left = report.total - done;
    char line[256];
    char accuracy[32] = "";
    if (iou >= 0) std::snprintf(accuracy, sizeof accuracy, ", shadow IoU %.3f", iou);
    std::snprintf(line, sizeof line, "%.3f ms +-%.1f%% (%zu %s%s)%s", timed.median,
                  100 * timed.relative_half_width(), samples.size(),
                  is_simulation_subsystem(c.subsystem) ? "steps" : "frames", noisy ? ", noisy" : "",
                  accuracy);
    progress << "[" << done << "/" << report.total << "] " << c.key << ": " << line << "  " << rate
             << " configs/s, ETA " << duration(left / std::max(rate, 1e-9)) << "\n";
    progress.flush();
  }
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace frameplan::measure
