#include "frameplan/sim/particles/update_kernels.h"

#include <immintrin.h>

namespace frameplan::sim::particles {

// The baseline: one particle at a time, vectorisation switched off on purpose.
__attribute__((optimize("no-tree-vectorize"))) void update_scalar(const ParticleSpan& p, const Motion& m) {
  const float hx = 0.5f * m.ax * m.dt * m.dt, hy = 0.5f * m.ay * m.dt * m.dt, hz = 0.5f * m.az * m.dt * m.dt;
  const float dvx = m.ax * m.dt, dvy = m.ay * m.dt, dvz = m.az * m.dt;
  for (std::size_t i = 0; i < p.count; ++i) {
    p.px[i] += p.vx[i] * m.dt + hx;
    p.py[i] += p.vy[i] * m.dt + hy;
    p.pz[i] += p.vz[i] * m.dt + hz;
    p.vx[i] += dvx;
    p.vy[i] += dvy;
    p.vz[i] += dvz;
    p.age[i] += m.dt;
  }
}

__attribute__((target("avx2,fma"))) void update_avx2(const ParticleSpan& p, const Motion& m) {
  const __m256 dt = _mm256_set1_ps(m.dt);
  const __m256 hx = _mm256_set1_ps(0.5f * m.ax * m.dt * m.dt);
  const __m256 hy = _mm256_set1_ps(0.5f * m.ay * m.dt * m.dt);
  const __m256 hz = _mm256_set1_ps(0.5f * m.az * m.dt * m.dt);
  const __m256 dvx = _mm256_set1_ps(m.ax * m.dt);
  const __m256 dvy = _mm256_set1_ps(m.ay * m.dt);
  const __m256 dvz = _mm256_set1_ps(m.az * m.dt);
  std::size_t i = 0;
  for (; i + 8 <= p.count; i += 8) {
    const __m256 vx = _mm256_loadu_ps(p.vx + i);
    const __m256 vy = _mm256_loadu_ps(p.vy + i);
    const __m256 vz = _mm256_loadu_ps(p.vz + i);
    _mm256_storeu_ps(p.px + i, _mm256_add_ps(_mm256_loadu_ps(p.px + i), _mm256_fmadd_ps(vx, dt, hx)));
    _mm256_storeu_ps(p.py + i, _mm256_add_ps(_mm256_loadu_ps(p.py + i), _mm256_fmadd_ps(vy, dt, hy)));
    _mm256_storeu_ps(p.pz + i, _mm256_add_ps(_mm256_loadu_ps(p.pz + i), _mm256_fmadd_ps(vz, dt, hz)));
    _mm256_storeu_ps(p.vx + i, _mm256_add_ps(vx, dvx));
    _mm256_storeu_ps(p.vy + i, _mm256_add_ps(vy, dvy));
    _mm256_storeu_ps(p.vz + i, _mm256_add_ps(vz, dvz));
    _mm256_storeu_ps(p.age + i, _mm256_add_ps(_mm256_loadu_ps(p.age + i), dt));
  }
  const float shx = 0.5f * m.ax * m.dt * m.dt, shy = 0.5f * m.ay * m.dt * m.dt, shz = 0.5f * m.az * m.dt * m.dt;
  for (; i < p.count; ++i) {
    p.px[i] += p.vx[i] * m.dt + shx;
    p.py[i] += p.vy[i] * m.dt + shy;
    p.pz[i] += p.vz[i] * m.dt + shz;
    p.vx[i] += m.ax * m.dt;
    p.vy[i] += m.ay * m.dt;
    p.vz[i] += m.az * m.dt;
    p.age[i] += m.dt;
  }
}

bool avx2_available() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

void collide_room(const ParticleSpan& p, float half_m, float radius_m, float restitution) {
  const float lim = half_m - radius_m;
  float* pos[3] = {p.px, p.py, p.pz};
  float* vel[3] = {p.vx, p.vy, p.vz};
  for (int a = 0; a < 3; ++a) {
    float* __restrict x = pos[a];
    float* __restrict v = vel[a];
    for (std::size_t i = 0; i < p.count; ++i) {  // branch-free: the compiler vectorises it
      const float over_hi = x[i] - lim, over_lo = -lim - x[i];
      const bool hi = over_hi > 0.0f, lo = over_lo > 0.0f;
      x[i] = hi ? lim - over_hi : (lo ? -lim + over_lo : x[i]);
      v[i] = (hi && v[i] > 0.0f) || (lo && v[i] < 0.0f) ? -restitution * v[i] : v[i];
    }
  }
}

}  // namespace frameplan::sim::particles
