// Effect presets (thesis 4.3.6, claim PA: fire, smoke, sparks, explosions, dust, tread
// marks, beams) read from data/effects/*.json. A preset is a list of emitters:
//
//   { "name": "sparks", "description": "...",
//     "emitters": [ { "name": "shower", "position": [0, 2, 0],
//                     "emitter_velocity": [0, 0, 0], "spawn_half_extents": [0.1, 0.1, 0.1],
//                     "rate_per_s": 600, "burst": 0, "time_to_live_s": [0.4, 0.9],
//                     "velocity": { "kind": "sphere", "mean": [0, 4, 0], "speed": [2, 6] },
//                     "acceleration": [0, -9.81, 0], "size_m": 0.03, "alpha": 1,
//                     "color": [1, 0.8, 0.3], "max_particles": 1500,
//                     "collide_with_room": true, "restitution": 0.4 } ] }
//
// "velocity" is { "kind": "box", "mean": [...], "spread": [...] } or
// { "kind": "sphere", "mean": [...], "speed": [min, max] }. Every key but "emitters" has a
// default (particles/settings.h); unknown keys are errors. Errors are EffectError, whose
// what() names the file, the JSON path and what was expected.
#ifndef FRAMEPLAN_SIM_PARTICLES_EFFECTS_H_
#define FRAMEPLAN_SIM_PARTICLES_EFFECTS_H_

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/sim/particles/settings.h"

namespace frameplan::sim::particles {

class EffectError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct EffectPreset {
  std::string name;
  std::string description;
  std::vector<EmitterSettings> emitters;
};

// `source` names the text in messages (usually its path).
EffectPreset parse_effect_preset(std::string_view json_text, const std::string& source);
EffectPreset read_effect_preset(const std::string& path);

// The presets shipped in data/effects (file stem = name).
const std::vector<std::string>& effect_preset_names();

}  // namespace frameplan::sim::particles

#endif  // FRAMEPLAN_SIM_PARTICLES_EFFECTS_H_
