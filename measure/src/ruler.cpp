#include "frameplan/measure/ruler.h"

#include <cstdio>
#include <exception>

namespace frameplan::measure {

scene::SceneSpec ruler_spec() {
  scene::SceneSpec s;
  s.width = 320;
  s.height = 180;
  s.mesh = "car";
  s.objects = 1;
  s.static_lights = 0;
  s.dynamic_lights = 2;
  s.budget_fps = 60;
  return s;
}

RulerReading read_ruler(const HarnessOptions& harness) {
  HarnessOptions o = harness;
  o.time_passes = false;
  o.repetition.warmup_frames = 3;
  o.repetition.min_frames = 20;
  o.repetition.max_frames = 60;
  o.repetition.target_relative_ci = 0.02;
  o.repetition.instances = 1;
  RulerReading r;
  try {
    const ConfigMeasurement m = measure_configuration(ruler_spec(), o);
    r.measured = m.frame_ms.median > 0;
    r.median_ms = m.frame_ms.median;
    r.ci_low_ms = m.frame_ms.ci_low;
    r.ci_high_ms = m.frame_ms.ci_high;
    r.frames = static_cast<int>(m.frames.size());
    if (!r.measured) r.error = "no frame was timed";
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

double Drift::relative() const {
  return before.measured && after.measured ? after.median_ms / before.median_ms - 1 : 0.0;
}

bool Drift::significant() const {
  return before.measured && after.measured &&
         (after.ci_low_ms > before.ci_high_ms || after.ci_high_ms < before.ci_low_ms);
}

std::string Drift::line() const {
  const char* what = "ruler (base frame, car, 320x180, 2 dynamic lights)";
  char buf[320];
  if (!before.measured || !after.measured) {
    std::snprintf(buf, sizeof buf, "%s: not measured (%s): the drift is unknown", what,
                  (!before.measured ? before.error : after.error).c_str());
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%s: %.2f ms before, %.2f ms after: the machine drifted %+.1f%% (%s)", what,
                before.median_ms, after.median_ms, 100 * relative(),
                significant() ? "beyond the ruler's noise" : "within the ruler's noise");
  return buf;
}

}  // namespace frameplan::measure
