// Runs a timeline (timeline.h) in the real renderer and measures every frame (thesis 4.1:
// a benchmark streaming per-frame performance data into the file-based database; F8).
//
// One GL platform for the whole run. Before the first step and before every structural
// step the renderer is rebuilt from the step's scene (untimed, like a level load: it is
// counted in TimelineRun::rebuilds and rebuild_ms, and followed by warmup_frames untimed
// frames); the CPU window restarts after a rebuild. Frame indices run on across steps,
// so scripted dynamic lights and the scripted camera continue where they were.
//
// Per timed frame (TimelineFrame), all around one Renderer::render_frame call:
// - frame_ms and the per-pass times: the renderer's (wall clock, glFinish at the frame's
//   edges, and at every pass's with time_passes; docs/design.md decision 3);
// - the counters, and the light and object counts the renderer drew;
// - CPU utilisation of the process in percent of one core, [0, cores * 100], for the frame
//   and min / max / average over the last window_frames frames (system_monitor.h);
// - gpu_busy_ms, the "GPU" busy time as docs/design.md decision 2 defines the GPU on llvmpipe
//   (rasterizer threads of this process): the wall time of the frame during which the
//   submitting thread was not running, i.e. waiting in glFinish (and implicit flushes)
//   for the rasterizer threads to finish the GL work = frame wall time - the submitting
//   thread's CPU time (CLOCK_THREAD_CPUTIME_ID). Preemption of the submitting thread by
//   other processes also lands here; involuntary_switches counts it, so a noisy frame is
//   visible. gpu_threads_cpu_ms is the CPU time the other threads (the rasterizers) used in
//   the frame, which can exceed the wall time with several rasterizer threads. On a real
//   GPU (EGL on NVIDIA) gpu_busy_ms is the same glFinish wait, and gpu_threads_cpu_ms is
//   the driver's helper threads.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "frameplan/measure/stats.h"
#include "frameplan/measure/system_monitor.h"
#include "frameplan/measure/timeline.h"
#include "frameplan/render/frame_stats.h"
#include "frameplan/render/platform.h"

namespace frameplan::measure {

struct TimelineRunOptions {
  render::PlatformKind platform = render::PlatformKind::kOsmesa;
  // Per-pass glFinish (see HarnessOptions::time_passes): per-pass times, slower frames.
  bool time_passes = false;
};

struct TimelineFrame {
  std::int64_t frame = 0;  // index rendered (runs on across steps)
  int step = 0;            // index into Timeline::steps
  int segment = 0;         // which (re)build of the renderer drew it
  int lights = 0;          // lights the renderer drew (FrameStats' per-light entries)
  int dynamic_lights = 0;
  int objects = 0;
  double frame_ms = 0;
  double ambient_ms = 0, prepare_ms = 0, shadow_ms = 0, lighting_ms = 0, reflection_ms = 0, post_ms = 0;
  double gpu_busy_ms = 0;
  double gpu_threads_cpu_ms = 0;
  double submit_cpu_ms = 0;  // the submitting thread's CPU time in the frame
  double cpu_percent = 0;
  WindowLoad cpu_window;
  std::int64_t involuntary_switches = 0;
  render::FrameCounters counters;
  std::array<double, 3> camera_position = {0, 0, 0};
};

struct TimelineRun {
  std::vector<TimelineFrame> frames;
  int rebuilds = 0;        // renderer builds, the first included
  double rebuild_ms = 0;   // all builds and their warm-up frames (untimed work)
  int cores = 1;           // usable_cores()
  std::string gl_renderer;
  std::string gl_version;
};

// Throws scene::SpecError / std::invalid_argument for a step's scene this build cannot
// render (named with the step's JSON path), render::PlatformError when GL cannot start.
TimelineRun run_timeline(const Timeline& timeline, const TimelineRunOptions& options);

// `frameplan bench --timeline`: runs the timeline and records it in the performance
// database: one configuration per renderer segment (variant "timeline", config_key
// "timeline=NAME;segment=K;steps=A-B"; features_json has the timeline, the segment's
// scene spec and the platform), one sample per frame (seq = frame index; passes_json the
// pass times, gpu_busy_ms, gpu_threads_cpu_ms, submit_cpu_ms; counters_json the counters,
// lights, dynamic_lights, objects, step, cpu_percent and its window min/max/avg,
// involuntary_switches) and summaries "timeline.frame_ms", "timeline.cpu_percent",
// "timeline.gpu_busy_ms" (prefixed so that the cost-model fits, which read "frame_ms"
// summaries of sweep configurations, leave them alone). Each segment is one transaction,
// written when it finishes.
struct TimelineBenchOptions {
  std::string db_path;
  TimelineRunOptions run;
  std::string git_revision;
  std::string command_line;
};

struct TimelineStepSummary {
  int step = 0;
  std::string change;  // timeline_change_name
  std::string label;
  int frames = 0, lights = 0, objects = 0;
  Summary frame_ms;
  Summary gpu_busy_ms;
  double cpu_percent_avg = 0, cpu_percent_min = 0, cpu_percent_max = 0;
};

struct TimelineBenchReport {
  std::string name;
  TimelineRun run;
  std::vector<TimelineStepSummary> steps;
  int configurations = 0;  // rows written
  std::int64_t samples = 0;
  double wall_seconds = 0;
};

TimelineBenchReport run_timeline_bench(const Timeline& timeline, const TimelineBenchOptions& options,
                                       std::ostream& progress);

// Per-step summaries of a run (also used by run_timeline_bench).
std::vector<TimelineStepSummary> summarize_steps(const Timeline& timeline, const TimelineRun& run);

}  // namespace frameplan::measure
