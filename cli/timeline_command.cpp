// frameplan bench --timeline TIMELINE.json --db FILE.sqlite [--time-passes] [--json]
// (registered by bench_command.cpp): runs a scripted timeline (measure/timeline.h) in the
// real renderer, writes one sample per frame into the performance database and prints a
// per-step summary.
#include "timeline_command.h"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "frameplan/measure/timeline_runner.h"
#include "frameplan_version.h"

namespace frameplan::cli {

int run_timeline_bench_command(const TimelineCliOptions& o) {
  const measure::Timeline timeline = measure::load_timeline(o.timeline);
  measure::TimelineBenchOptions t;
  t.db_path = o.db;
  t.run.platform = *render::parse_platform(o.platform);
  t.run.time_passes = o.time_passes;
  t.git_revision = FRAMEPLAN_GIT_REVISION;
  t.command_line = o.command_line;
  const measure::TimelineBenchReport r = measure::run_timeline_bench(timeline, t, std::cerr);
  if (o.json) {
    nlohmann::json steps = nlohmann::json::array();
    for (const measure::TimelineStepSummary& s : r.steps) {
      steps.push_back({{"step", s.step},
                       {"change", s.change},
                       {"label", s.label},
                       {"frames", s.frames},
                       {"lights", s.lights},
                       {"objects", s.objects},
                       {"frame_ms_median", s.frame_ms.median},
                       {"frame_ms_mad", s.frame_ms.mad},
                       {"gpu_busy_ms_median", s.gpu_busy_ms.median},
                       {"cpu_percent", {{"min", s.cpu_percent_min}, {"max", s.cpu_percent_max}, {"avg", s.cpu_percent_avg}}}});
    }
    std::cout << nlohmann::json{{"timeline", r.name},
                                {"db", o.db},
                                {"frames", r.run.frames.size()},
                                {"rebuilds", r.run.rebuilds},
                                {"rebuild_ms", r.run.rebuild_ms},
                                {"cores", r.run.cores},
                                {"gl_renderer", r.run.gl_renderer},
                                {"configurations", r.configurations},
                                {"samples", r.samples},
                                {"wall_seconds", r.wall_seconds},
                                {"steps", steps}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::cout << r.name << ": " << r.run.frames.size() << " frames in " << r.run.rebuilds << " renderer builds ("
            << r.run.rebuild_ms << " ms untimed), " << r.configurations << " configurations and " << r.samples
            << " samples written to " << o.db << "\n";
  std::cout << "  step  change           frames  lights  objects  frame ms (median)  GPU busy ms  CPU % min/avg/max (of "
            << r.run.cores * 100 << ")\n";
  for (const measure::TimelineStepSummary& s : r.steps) {
    char line[256];
    std::snprintf(line, sizeof line, "  %4d  %-15s  %6d  %6d  %7d  %17.3f  %11.3f  %5.0f / %5.0f / %5.0f", s.step,
                  s.change.c_str(), s.frames, s.lights, s.objects, s.frame_ms.median, s.gpu_busy_ms.median,
                  s.cpu_percent_min, s.cpu_percent_avg, s.cpu_percent_max);
    std::cout << line << (s.label.empty() ? "" : "  " + s.label) << "\n";
  }
  return kExitOk;
}

}  // namespace frameplan::cli
