// What accuracy costs in time on the GPU paths: the rows of sim/accuracy.h for
// GpuWorld and GpuParticleSystem, for `frameplan accuracy --subsystem physics|particles`.
//
// Physics: the same scene (options.which: sphere_room or box_room), time step and duration as
// sim::physics_accuracy, each level on the GPU against the CPU's very_high at dt/16 (the same
// reference, sim::physics_reference): RMS position and velocity error (m, m/s), for boxes the
// RMS orientation angle (rad); error = position error. Time per step includes glFinish.
// Particles: the same emitter and seed as sim::particles_accuracy, each level on the GPU;
// the initial states come from a CPU system of the same seed (the same particles by
// construction, gpu_particles.h), and error = position_error = the largest distance of a
// live GPU particle from its closed form P0 + V0 t + a t^2 / 2 (m); velocity likewise.
#pragma once

#include <vector>

#include "frameplan/sim/accuracy.h"

namespace frameplan::render {

class Platform;

// Rows for off, low, high, very_high. Throws std::invalid_argument for invalid options.
// `reference`: sim::physics_reference(options) when the caller has it; computed when null.
std::vector<sim::AccuracyRow> gpu_physics_accuracy(Platform& platform, const sim::PhysicsAccuracyOptions& options,
                                                   const sim::PhysicsState* reference = nullptr);
// Rows for low, medium, high, very_high. Throws std::invalid_argument for invalid options.
std::vector<sim::AccuracyRow> gpu_particles_accuracy(Platform& platform, const sim::ParticleAccuracyOptions& options);

}  // namespace frameplan::render
