#include "frameplan/measure/heap.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "frameplan/measure/perf_db.h"

namespace frameplan::measure {
namespace {

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// What llvmpipe does each frame: allocate its bins, write them, free them all.
void frame_like_cycle() {
  std::vector<void*> blocks;
  for (int i = 0; i < 32; ++i) {
    void* p = std::malloc(256 << 10);  // 8 MiB in all, in blocks above glibc's 128 KiB
    std::memset(p, i, 256 << 10);
    blocks.push_back(p);
  }
  for (void* p : blocks) std::free(p);
}

// Each test runs in its own process (gtest_discover_tests), so the policy starts at the
// C library's default.
TEST(Heap, StartsAtTheDefaultAndTheMachineSaysSo) {
  EXPECT_EQ(heap_policy(), "");
  EXPECT_EQ(probe_machine().heap, "");
}

TEST(Heap, KeptResidentMemoryIsNotFaultedInAgain) {
  if (!kHeapCanBeKept) {
    // An AddressSanitizer build: nothing to keep, and nothing claimed.
    EXPECT_FALSE(keep_heap_resident());
    EXPECT_EQ(heap_policy(), "");
    EXPECT_EQ(probe_machine().heap, "");
    return;
  }
  ASSERT_TRUE(keep_heap_resident());
  EXPECT_TRUE(keep_heap_resident());  // idempotent
  EXPECT_EQ(heap_policy(), kHeapResident);
  EXPECT_EQ(probe_machine().heap, kHeapResident);
  frame_like_cycle();  // the first touches its pages once
  const long before = minor_faults();
  for (int i = 0; i < 10; ++i) frame_like_cycle();
  // Ten cycles of 8 MiB are 20480 pages; trimmed each time they would all fault again.
  // Kept, none need to (a few for whatever else the process touches).
  EXPECT_LT(minor_faults() - before, 200);
}

}  // namespace
}  // namespace frameplan::measure
