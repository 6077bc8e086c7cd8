// The ruler's drift (measure/ruler.h) in a command's --json output.
#pragma once

#include <nlohmann/json.hpp>

#include "frameplan/measure/ruler.h"

namespace frameplan::cli {

inline nlohmann::json drift_json(const measure::Drift& d) {
  const auto reading = [](const measure::RulerReading& r) {
    return r.measured ? nlohmann::json{{"median_ms", r.median_ms}, {"ci95_ms", {r.ci_low_ms, r.ci_high_ms}}, {"frames", r.frames}}
                      : nlohmann::json{{"error", r.error}};
  };
  return {{"before", reading(d.before)},
          {"after", reading(d.after)},
          {"relative", d.relative()},
          {"significant", d.significant()},
          {"line", d.line()}};
}

}  // namespace frameplan::cli
