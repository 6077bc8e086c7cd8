// Timelines: scripted scenes for the frame harness (thesis 4.1: "scripted camera
// movement, object and light additions"). A timeline is a base scene and a list
// of steps; each step makes one change and then lasts `frames` frames. data/timelines/
// holds examples.
//
//   {
//     "name": "lights_in_and_out",
//     "about": "free text",
//     "base": { scene-spec keys (docs/design.md), as in data/scenarios },
//     "warmup_frames": 2,     // untimed frames after each (re)build, default 2
//     "window_frames": 30,    // CPU utilisation window (system_monitor.h), default 30
//     "steps": [
//       { "frames": 20 },                                            // hold
//       { "frames": 20, "add_lights": { "static": 0, "dynamic": 2 } },
//       { "frames": 20, "remove_lights": { "dynamic": 1 } },
//       { "frames": 20, "add_objects": 4 },
//       { "frames": 20, "remove_objects": 2 },
//       { "frames": 20, "caster_distance": 40 },
//       { "frames": 20, "move_object": { "to": [0, -10, 5] } },
//       { "frames": 30, "move_light": { "dynamic": 0, "to": [10, 30, -5] } },
//       { "frames": 60, "camera_path": [
//           { "frame": 0,  "position": [0, 0, -30], "target": [0, 0, 0], "fov_deg": 60 },
//           { "frame": 59, "position": [20, 5, -20], "target": [0, 0, 0] } ] },
//       ...
//     ]
//   }
//
// A step holds at most one change (none = hold); "label" is optional free text.
//
// Structural changes rebuild the renderer before the step, untimed, like a level load:
// add_lights / remove_lights (counts of static and dynamic lights; removing takes the last
// ones of that kind), add_objects / remove_objects, caster_distance (the script places the
// objects and the camera from it), move_object (object 0 to `to`, i.e. the spec's
// mesh_position: the renderer uploads object transforms once and the shadow algorithms
// build their geometry at setup, so an object moves by a rebuild, not per frame).
// Per-frame changes, no rebuild (render::Renderer::FrameOverrides):
// - move_light: dynamic light `dynamic` (0-based among the dynamic lights) goes in a
//   straight line from where it is at the step's first frame to `to` at its last frame and
//   then stays there (pinned; its scripted circling stops). Static lights do not move
//   (octree_sse relies on that), so only dynamic lights can be moved. A pin survives later
//   rebuilds while the light exists.
// - camera_path: keyframes at frames relative to the step's start (strictly increasing,
//   in [0, frames - 1]); position, target and fov_deg are interpolated linearly, held
//   before the first and after the last keyframe; after the step the camera stays at the
//   last keyframe (later steps, rebuilds included, keep it) until the next camera_path.
//
// Every step's scene is checked as a scene spec when the timeline is read, so a step that
// would make an invalid scene (e.g. remove more lights than there are) is reported then.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::measure {

enum class TimelineChange {
  kHold,
  kAddLights,
  kRemoveLights,
  kAddObjects,
  kRemoveObjects,
  kCasterDistance,
  kMoveObject,
  kMoveLight,
  kCameraPath,
};
// The JSON key ("hold" for none).
const char* timeline_change_name(TimelineChange change);
bool is_structural(TimelineChange change);

struct CameraKeyframe {
  int frame = 0;  // relative to the step's first frame
  scene::Vec3 position = {0, 0, 0};
  scene::Vec3 target = {0, 0, 1};
  double fov_deg = 60;
};

struct LightMove {
  int dynamic_index = 0;  // among the dynamic lights (light static_lights + index)
  scene::Vec3 to = {0, 0, 0};
};

struct TimelineStep {
  std::string json_path;  // "steps[3]", for messages
  std::string label;
  TimelineChange change = TimelineChange::kHold;
  int frames = 1;
  scene::SceneSpec spec;  // the scene during this step (after the change)
  LightMove light_move;   // kMoveLight
  std::vector<CameraKeyframe> camera_path;  // kCameraPath
};

struct Timeline {
  std::string name;
  std::string file;
  std::string about;
  int warmup_frames = 2;   // in [0, 1000]
  int window_frames = 30;  // in [1, 100000]
  std::vector<TimelineStep> steps;
  std::int64_t total_frames() const;  // timed frames: the sum of the steps' frames
};

// Throws scene::SpecError (a std::invalid_argument) naming the source, the JSON path
// (e.g. "steps[2].remove_lights.dynamic") and what was expected.
Timeline parse_timeline(const std::string& json_text, const std::string& source);
Timeline load_timeline(const std::string& path);

}  // namespace frameplan::measure
