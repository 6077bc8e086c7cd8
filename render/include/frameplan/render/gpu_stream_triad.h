// A STREAM-style triad on the GPU (a[i] = b[i] + s c[i] over float storage buffers, one
// compute invocation per element), so GPU particle updates per second can be set against
// the bandwidth the same device reaches. Bytes per element: 12 (two 4-byte reads,
// one 4-byte write), as STREAM counts them. On llvmpipe the "GPU" is the CPU's cores and
// memory, so this measures the host's bandwidth through Mesa's compute path.
#pragma once

#include <cstddef>
#include <memory>

namespace frameplan::render {

class Platform;

class GpuStreamTriad {
 public:
  // Allocates three buffers of `elements` floats (b = 1, c = 2). Throws std::invalid_argument
  // for 0 elements, std::runtime_error when storage or the shader cannot be made.
  GpuStreamTriad(Platform& platform, std::size_t elements);
  ~GpuStreamTriad();
  GpuStreamTriad(const GpuStreamTriad&) = delete;
  GpuStreamTriad& operator=(const GpuStreamTriad&) = delete;

  // One triad with scalar `s`, waited for (glFinish).
  void run(float s);
  // a[i] for a check (reads the buffer back).
  float element(std::size_t i) const;
  std::size_t elements() const;
  static constexpr double kBytesPerElement = 12.0;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::render
