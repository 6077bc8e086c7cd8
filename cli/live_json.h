// The live engine's switches (validate/live.h) in a command's --json output: `run` and
// `validate --mode live`.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "frameplan/validate/live.h"

namespace frameplan::cli {

inline nlohmann::json live_switches_json(const std::vector<validate::LiveSwitch>& switches) {
  nlohmann::json out = nlohmann::json::array();
  for (const validate::LiveSwitch& w : switches) {
    out.push_back({{"frame", w.frame}, {"subsystem", w.subsystem}, {"from", w.from}, {"to", w.to},
                   {"stall_ms", w.stall_ms}, {"what", w.what}});
  }
  return out;
}

}  // namespace frameplan::cli
