// The frame harness: renders one configuration in the real renderer and measures it per
// frame, repeating until the median is stable (thesis 4.1; docs/design.md decisions 2, 3).
//
// Per frame it records the frame time and per-pass times (wall clock with glFinish at the
// edges), the work counters, and the process's CPU utilisation over the frame (user +
// system CPU time from getrusage over wall time, as a share of all cores: on llvmpipe the
// "GPU" is rasterizer threads in this process, so this is the machine's load). Over the
// window it keeps the minimum, maximum and average utilisation (thesis F8). Frames are
// rendered in batches of `min_frames` after the warm-up, until the median's 95% interval
// is within `target_relative_ci` of it or `max_frames` is reached; a summary still wider
// than `noisy_relative_ci` is flagged noisy.
//
// Which frames: the scene is animated (scene_script.h: the camera swings over 240 frames,
// dynamic lights circle), and a frame's cost follows the view: a heavy mesh's frames differ
// by several per cent across the swing (data/perf/84017e46351272e3/README.md). Consecutive
// frames from the start would make the
// median depend on how many frames the stopping rule happened to take (15 frames see a
// sixteenth of the swing, 60 a quarter), so the n-th timed frame shows animation frame
// sampled_frame(n), a low-discrepancy sequence over the swing period: any prefix samples
// the whole animation, and the median estimates the median over the whole cycle.
//
// After every timed frame (outside its timing) the harness times the host probe
// (host_probe.h) and notes the CPU the thread is on: the row says how fast the host ran
// and where. With pin_fastest_cpu the thread is first pinned to the CPU whose probe is
// fastest, for the configuration.
//
// With `instances` K > 1 the configuration lives in K fresh instances at once (each its
// own context, renderer and shadow technique, each warmed up), and every batch is split
// round-robin among them (timed frame n in instance n mod K), so the pooled frames follow
// the same schedule as one instance's would, and each instance's frames are spread over
// the whole measuring window (drift in time falls on all alike).
// The summary is over the pooled frames; each instance's own median is kept, and the
// configuration is also flagged noisy when those medians spread (max - min) by more than
// twice `noisy_relative_ci` of the pooled median: the frames' interval cannot see that.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "frameplan/measure/host_probe.h"
#include "frameplan/measure/stats.h"
#include "frameplan/measure/sweep.h"
#include "frameplan/render/frame_stats.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/shadow_technique.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::measure {

struct HarnessOptions {
  render::PlatformKind platform = render::PlatformKind::kOsmesa;
  RepetitionPolicy repetition;
  // glFinish around every pass gives per-pass times but serialises the passes and slows
  // the frame (markedly on llvmpipe), so frame totals are measured without it.
  bool time_passes = false;
  // Pin the measuring thread, for each configuration, to the CPU with the fastest host
  // probe (host_probe.h: FastestCpuPin), once its contexts exist: llvmpipe's rasterizer
  // threads (LP_NUM_THREADS > 0) keep the process's CPUs. Off: the kernel places it.
  bool pin_fastest_cpu = false;
};

struct FrameSample {
  double frame_ms = 0;
  double ambient_ms = 0;
  double shadow_ms = 0;
  double lighting_ms = 0;
  double prepare_ms = 0;
  double reflection_ms = 0;    // the reflection grouping's cube map and reflective object
  double post_ms = 0;          // the post-processing chain
  double cpu_utilisation = 0;  // share of all cores busy in this process during the frame
  double host_probe_ms = 0;    // the host probe timed right after the frame (host_probe.h)
  int cpu = -1;                // the CPU the measuring thread was on after the frame
  int instance = 0;            // which instance rendered it (0 .. instances - 1)
  std::int64_t frame_index = 0;  // the animation frame it showed
  render::FrameCounters counters;
};

struct ConfigMeasurement {
  std::vector<FrameSample> frames;  // the timed frames (warm-up dropped)
  Summary frame_ms;
  Summary host_probe_ms;  // over the frames' probes: how fast the host ran meanwhile
  int pinned_cpu = -1;    // pin_fastest_cpu: the CPU chosen (-1: none pinned)
  std::vector<CpuProbe> cpu_probes;  // pin_fastest_cpu: each CPU's median probe
  bool converged = false;  // the interval reached the target before max_frames
  bool noisy = false;
  std::vector<double> instance_medians;  // one per instance, in instance order
  double instance_spread = 0;            // (max - min) of instance_medians / frame_ms.median
  double cpu_utilisation_min = 0, cpu_utilisation_max = 0, cpu_utilisation_avg = 0;
  std::string gl_renderer;
  std::string gl_version;
};

// The animation frame the n-th timed frame (0-based) of a configuration shows: the
// golden-ratio sequence over render::kCameraSwingPeriodFrames, in [0, 240).
std::int64_t sampled_frame(int n);

// The shadow technique the spec calls for (nullptr for none). Subsystems this build cannot
// render yet are refused by name (std::invalid_argument) rather than measured as
// something else. Shared by measure_configuration and the timeline runner.
std::unique_ptr<render::ShadowTechnique> shadow_technique_for(const scene::SceneSpec& spec);

// Throws std::invalid_argument for a spec calling for a variant this build cannot render
// (named), render::PlatformError when the platform cannot start.
ConfigMeasurement measure_configuration(const scene::SceneSpec& spec,
                                        const HarnessOptions& options);

}  // namespace frameplan::measure
