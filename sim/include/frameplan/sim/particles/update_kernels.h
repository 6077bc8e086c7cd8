// The particle update over structure-of-arrays floats, exact for constant acceleration:
//   P' = P + V t + a t^2 / 2,  V' = V + a t,  age' = age + t.
// A scalar version (compiled with vectorisation off, the baseline) and an AVX2+FMA version
// (8 particles per instruction, chosen at run time when the CPU has it); both are
// benchmarked side by side in measure/benchmarks/particles_benchmark.cpp.
// Bytes per particle per update: 7 floats read and written (28 + 28 bytes).
#ifndef FRAMEPLAN_SIM_PARTICLES_UPDATE_KERNELS_H_
#define FRAMEPLAN_SIM_PARTICLES_UPDATE_KERNELS_H_

#include <cstddef>

namespace frameplan::sim::particles {

struct ParticleSpan {
  float* px;
  float* py;
  float* pz;
  float* vx;
  float* vy;
  float* vz;
  float* age;
  std::size_t count;
};

struct Motion {
  float ax, ay, az;  // acceleration, m/s^2
  float dt;          // s
};

void update_scalar(const ParticleSpan& p, const Motion& m);
// Requires avx2_available().
void update_avx2(const ParticleSpan& p, const Motion& m);
bool avx2_available();

// Reflects particles off the room's faces (half edge `half_m`, particle radius `radius_m`),
// scaling the normal velocity by `restitution`.
void collide_room(const ParticleSpan& p, float half_m, float radius_m, float restitution);

}  // namespace frameplan::sim::particles

#endif  // FRAMEPLAN_SIM_PARTICLES_UPDATE_KERNELS_H_
