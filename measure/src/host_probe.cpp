#include "frameplan/measure/host_probe.h"

#include <sched.h>

#include <algorithm>
#include <array>
#include <chrono>

namespace frameplan::measure {
namespace {

constexpr int kElements = 4096;  // 16 KiB of floats
constexpr int kRounds = 64;

// The probe's work; returns the array's sum so the compiler must do all of it. Each element
// follows x <- x * (1 - 2^-10) + 2^-10, whose fixed point is 1 (the tests' closed form).
double probe_work() {
  alignas(64) std::array<float, kElements> a;
  for (int i = 0; i < kElements; ++i) a[i] = 1.0f + static_cast<float>(i) * 1e-6f;
  for (int r = 0; r < kRounds; ++r) {
    for (int i = 0; i < kElements; ++i) a[i] = a[i] * 0.9990234375f + 0.0009765625f;
  }
  double sum = 0;
  for (float v : a) sum += v;
  return sum;
}

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

bool set_cpus(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  return !cpus.empty() && sched_setaffinity(0, sizeof set, &set) == 0;
}

}  // namespace

double host_probe_ms() {
  const auto t0 = std::chrono::steady_clock::now();
  volatile double sink = probe_work();
  (void)sink;
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double host_probe_checksum() { return probe_work(); }

int current_cpu() { return sched_getcpu(); }

std::vector<CpuProbe> probe_cpus(int probes) {
  const std::vector<int> before = allowed_cpus();
  std::vector<CpuProbe> out;
  if (before.empty() || probes < 1) return out;
  std::vector<double> times(static_cast<std::size_t>(probes));
  for (int cpu : before) {
    if (!set_cpus({cpu})) continue;
    for (double& t : times) t = host_probe_ms();
    std::nth_element(times.begin(), times.begin() + probes / 2, times.end());
    out.push_back({cpu, times[static_cast<std::size_t>(probes / 2)]});
  }
  set_cpus(before);
  return out;
}

FastestCpuPin::FastestCpuPin(int probes_per_cpu) : previous_(allowed_cpus()) {
  if (previous_.size() < 2) return;
  probes_ = probe_cpus(probes_per_cpu);
  if (probes_.empty()) return;
  const auto best = std::min_element(probes_.begin(), probes_.end(),
                                     [](const CpuProbe& a, const CpuProbe& b) {
                                       return a.median_ms < b.median_ms;
                                     });
  if (set_cpus({best->cpu})) cpu_ = best->cpu;
}

FastestCpuPin::~FastestCpuPin() {
  if (cpu_ >= 0) set_cpus(previous_);
}

}  // namespace frameplan::measure
