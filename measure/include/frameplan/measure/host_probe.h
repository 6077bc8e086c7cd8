// The host probe: a fixed piece of CPU work, timed beside the measurements, that says how
// fast the core under the measuring thread ran at the time; and the choice of the core a
// single-threaded measurement runs on.
//
// Why: on a shared virtual machine one virtual CPU can be slower than the other for
// minutes at a time, by far more than a model's error (data/perf/6aec72d885c7b916/README.md,
// "One CPU slower than the other"). Unpinned, the thread runs on whichever the kernel
// picks, so a row measured on the slow one comes out slow and steady: its own interval
// cannot see it, and it is one reason the passes of a dataset measured unpinned disagree
// far more often than passes measured pinned to the faster CPU (same README).
//
// The work: 64 rounds of a multiply-add over 4096 floats (16 KiB: it stays in the L1
// cache, so it evicts little of the renderer's data and never waits on memory), a small
// fraction of a frame.
// On a slow CPU its median over many probes is longer than the fast one's while its
// minimum is the same: the slow CPU loses time in slices shorter than a frame. So a probe
// is judged by the median of many, never by one.
#pragma once

#include <vector>

namespace frameplan::measure {

// One probe: its wall time in milliseconds (steady_clock).
double host_probe_ms();
// The probe's result, the sum over its array: the same every call (the tests check it
// against the closed form, so the work cannot be elided).
double host_probe_checksum();

struct CpuProbe {
  int cpu = -1;
  double median_ms = 0;  // of `probes` probes on that CPU
};

// Moves the calling thread onto each CPU it may run on in turn, times `probes` probes on
// each, and gives its affinity back. Empty when the affinity cannot be read or set.
std::vector<CpuProbe> probe_cpus(int probes);

// Pins the calling thread (only it: threads it has already started keep theirs) to the CPU
// with the fastest median probe while in scope, and restores its affinity after. With one
// CPU to choose from, or when affinity cannot be set, it pins nothing (cpu() is -1).
class FastestCpuPin {
 public:
  explicit FastestCpuPin(int probes_per_cpu = 50);
  ~FastestCpuPin();
  FastestCpuPin(const FastestCpuPin&) = delete;
  FastestCpuPin& operator=(const FastestCpuPin&) = delete;

  int cpu() const { return cpu_; }
  const std::vector<CpuProbe>& probes() const { return probes_; }

 private:
  std::vector<CpuProbe> probes_;
  int cpu_ = -1;
  std::vector<int> previous_;  // the CPUs the thread could run on before
};

// The CPU the calling thread is running on now (-1 if unknown).
int current_cpu();

}  // namespace frameplan::measure
