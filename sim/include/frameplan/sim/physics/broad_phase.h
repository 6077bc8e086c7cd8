// Broad phase: a uniform hashed grid over axis-aligned bounding boxes.
//
// The cell edge is twice the median box extent, so an ordinary box touches at most 8 cells;
// boxes larger than a cell (walls, slopes) go on a short "large" list tested against every
// box. Each box is entered into the cells it overlaps, entries are counting-sorted by hash
// bucket (Fibonacci hashing of the cell), and a pair is reported only from the cell that
// holds the minimum corner of the two boxes' intersection, so every overlapping pair appears
// exactly once. Output is in bucket order, then large-list order: the same for any thread
// count (buckets are scanned in fixed chunks, each with its own output).
#ifndef FRAMEPLAN_SIM_PHYSICS_BROAD_PHASE_H_
#define FRAMEPLAN_SIM_PHYSICS_BROAD_PHASE_H_

#include <cstdint>
#include <utility>
#include <vector>

namespace frameplan::sim::physics {

// Boxes as structure of arrays: min_x[i] .. max_z[i]. `skip_pair[i]` true for boxes whose
// pairs with other skip boxes are not wanted (static against static).
struct AabbSoa {
  const double* min_x;
  const double* min_y;
  const double* min_z;
  const double* max_x;
  const double* max_y;
  const double* max_z;
  const std::uint8_t* is_static;
  std::size_t count;
};

class UniformGrid {
 public:
  // Replaces `pairs` with every overlapping pair (i < j), not both static, scanning on up to
  // `threads` OpenMP threads (0 = the OpenMP default).
  void find_pairs(const AabbSoa& boxes, int threads,
                  std::vector<std::pair<std::uint32_t, std::uint32_t>>* pairs);
  // Candidate pairs tested in the last call (the work counter).
  std::uint64_t tests() const { return tests_; }

 private:
  struct Entry {
    std::uint64_t cell;
    std::uint32_t body;
    std::uint32_t bucket;
  };
  std::vector<Entry> entries_, sorted_;
  std::vector<std::uint32_t> bucket_start_, fill_;
  std::vector<std::uint32_t> large_;
  struct alignas(64) ChunkPairs {  // one cache line apart: no false sharing between threads
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  };
  std::vector<double> extents_, sorted_extents_;
  std::vector<ChunkPairs> chunk_pairs_;
  std::uint64_t tests_ = 0;
};

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_BROAD_PHASE_H_
