// The simulations a spec calls for, run beside its drawing (`frameplan run`, run.h's
// FrameSimulation): physics and particles, each on the device its variant names.
//
// Physics: the spec's objects are the bodies. Spheres of the drawn objects' bounding radius
// (SceneScript::object_radius) start at random places in the lower half of the room, with
// random velocities (sim/physics/scenes.h's sphere room at the spec's seed), and each frame
// steps the world by 1 / budget_fps and moves the drawn objects to the bodies (position and
// orientation). A GPU world's bodies are read back for the drawing; the read-back is part
// of its step's time.
//
// Particles: the measured sweeps' steady emitter (sim/particles/settings.h) with the spec's
// particles, updated each frame by 1 / budget_fps, drawn as camera-facing quads into the
// scene after its lit passes (Renderer::set_extra_draw). A GPU system is drawn straight from
// its buffer.
//
// A subsystem the spec does not call for, or leaves to `auto` (run does not select), is
// not simulated and costs nothing.
#pragma once

#include <memory>

#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

// Throws std::invalid_argument for a variant this build cannot simulate or a body count the
// room cannot hold apart.
std::unique_ptr<FrameSimulation> make_scene_simulation(Platform& platform, const scene::SceneSpec& spec,
                                                       Renderer& renderer);

}  // namespace frameplan::render
