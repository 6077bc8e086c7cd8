// The OpenMP team size of the CPU paths (physics and particles): the threads asked for,
// else OpenMP's own default; one thread where the build has no OpenMP.
#pragma once

#ifdef _OPENMP
#include <omp.h>
#endif

namespace frameplan::sim {

inline int thread_count(int threads) {
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

}  // namespace frameplan::sim
