// The host probe and the choice of the fastest CPU (measure/host_probe.h): the probe does
// all its work (its checksum against the closed form), and choosing a CPU gives the
// thread's affinity back exactly as it found it. Which CPU is faster is the host's, so no
// test asserts it; FastestCpuPin's pick is checked against its own probes.
#include <gtest/gtest.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "frameplan/measure/host_probe.h"

namespace frameplan::measure {
namespace {

std::vector<int> affinity() {
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

void set_affinity(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  ASSERT_EQ(sched_setaffinity(0, sizeof set, &set), 0);
}

TEST(HostProbe, DoesAllItsWork) {
  // Element i starts at 1 + i 1e-6 and goes 64 times through x <- x c + (1 - c), c = 1 - 2^-10,
  // so it ends at 1 + i 1e-6 c^64: the sum is 4096 + 1e-6 c^64 (4095 x 4096 / 2). Float
  // rounding over 64 rounds moves it by far less than 1e-3.
  const double c64 = std::pow(1.0 - 1.0 / 1024.0, 64);
  const double expected = 4096.0 + 1e-6 * c64 * 4095.0 * 4096.0 / 2.0;
  EXPECT_NEAR(host_probe_checksum(), expected, 1e-3);
  EXPECT_EQ(host_probe_checksum(), host_probe_checksum());
  const double ms = host_probe_ms();
  EXPECT_TRUE(std::isfinite(ms));
  EXPECT_GT(ms, 0.0);
}

TEST(HostProbe, ProbesEveryAllowedCpuAndGivesTheAffinityBack) {
  const std::vector<int> before = affinity();
  const std::vector<CpuProbe> probes = probe_cpus(5);
  ASSERT_EQ(probes.size(), before.size());
  for (std::size_t i = 0; i < probes.size(); ++i) {
    EXPECT_EQ(probes[i].cpu, before[i]);
    EXPECT_GT(probes[i].median_ms, 0.0);
  }
  EXPECT_EQ(affinity(), before);
  EXPECT_TRUE(probe_cpus(0).empty());
}

TEST(HostProbe, PinsToTheFastestProbedCpuWhileInScope) {
  const std::vector<int> before = affinity();
  {
    const FastestCpuPin pin(5);
    if (before.size() < 2) {
      EXPECT_EQ(pin.cpu(), -1);  // nothing to choose between
    } else {
      ASSERT_EQ(pin.probes().size(), before.size());
      const auto best = std::min_element(
          pin.probes().begin(), pin.probes().end(),
          [](const CpuProbe& a, const CpuProbe& b) { return a.median_ms < b.median_ms; });
      EXPECT_EQ(pin.cpu(), best->cpu);
      EXPECT_EQ(affinity(), std::vector<int>{pin.cpu()});
      EXPECT_EQ(current_cpu(), pin.cpu());
    }
  }
  EXPECT_EQ(affinity(), before);
}

TEST(HostProbe, OneCpuToChooseFromPinsNothing) {
  const std::vector<int> before = affinity();
  set_affinity({before.front()});
  {
    const FastestCpuPin pin(5);
    EXPECT_EQ(pin.cpu(), -1);
    EXPECT_TRUE(pin.probes().empty());
    EXPECT_EQ(affinity(), std::vector<int>{before.front()});
  }
  EXPECT_EQ(affinity(), std::vector<int>{before.front()});
  set_affinity(before);
}

}  // namespace
}  // namespace frameplan::measure
