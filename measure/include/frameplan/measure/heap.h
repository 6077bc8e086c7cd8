// What the C library does with the memory the renderer frees, a part of the set-up a
// frame time is measured in (MachineInfo::heap, like LP_NUM_THREADS).
//
// llvmpipe builds each frame's command bins in memory it frees when the frame is
// rasterized. By default glibc gives a freed stretch at the top of the heap back to the
// kernel once it exceeds 128 KiB (M_TRIM_THRESHOLD), so the next frame faults every page
// of it in again: zeroed by the kernel, and on a virtual machine each fault is also a
// trip through the hypervisor. That cost is the allocator's and the kernel's, not the
// rendering's, and it is not steady: it sets in only once a frame's bins outgrow the
// threshold (a knee in the light count), and it costs what the host makes a page fault
// cost at the moment. On a virtual machine a heavy frame can take several times as long
// with the heap trimmed as with it kept, nearly all of the difference page faults
// (`perf stat -e page-faults frameplan run`; data/perf/6aec72d885c7b916/README.md, "Why
// the heap is kept").
//
// keep_heap_resident() keeps freed memory mapped for the process's life: no trimming, and
// no per-allocation mmap below 32 MiB. `frameplan bench` and `frameplan run` do it unless
// told `--heap trim`; `validate` and `report` do what their models' rows were measured
// with. glibc cannot be put back to its default afterwards, so this is decided once, at
// the start of a command, before its first GL context.
#pragma once

#include <string>

namespace frameplan::measure {

// MachineInfo::heap's values: "" for the C library's default, kHeapResident once
// keep_heap_resident() has run in this process.
inline constexpr const char* kHeapResident = "resident";

// AddressSanitizer replaces malloc with its own allocator, which has no glibc heap to
// keep: in such a build keep_heap_resident() does nothing and returns false.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kHeapCanBeKept = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kHeapCanBeKept = false;
#else
inline constexpr bool kHeapCanBeKept = true;
#endif
#else
inline constexpr bool kHeapCanBeKept = true;
#endif

// Keeps freed memory mapped from now on (glibc mallopt). Idempotent. Returns false when
// it cannot (kHeapCanBeKept false, or the C library refused); heap_policy() stays "".
bool keep_heap_resident();

// This process's policy: "" or kHeapResident.
std::string heap_policy();

}  // namespace frameplan::measure
