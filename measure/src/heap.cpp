#include "frameplan/measure/heap.h"

#include <malloc.h>

#include <atomic>

namespace frameplan::measure {
namespace {
std::atomic<bool> g_resident{false};
}  // namespace

bool keep_heap_resident() {
  if (g_resident.load()) return true;
  if (!kHeapCanBeKept) return false;
  // Trimming off: a freed top of the heap stays mapped. The largest mmap threshold glibc
  // accepts (32 MiB on 64-bit): setting the trim threshold also turns off glibc's
  // adjusting of this threshold, which would otherwise stay at 128 KiB and map and unmap
  // every larger block on each allocation.
  constexpr int kTrim = 1 << 30;
  constexpr int kMmap = 32 << 20;
  const bool ok = mallopt(M_TRIM_THRESHOLD, kTrim) == 1 && mallopt(M_MMAP_THRESHOLD, kMmap) == 1;
  if (ok) g_resident.store(true);
  return ok;
}

std::string heap_policy() { return g_resident.load() ? kHeapResident : ""; }

}  // namespace frameplan::measure
