#include "frameplan/sim/physics/broad_phase.h"

#include <algorithm>
#include <cmath>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../threads.h"

namespace frameplan::sim::physics {
namespace {

constexpr std::int64_t kCellBias = 1 << 20;

std::uint64_t pack_cell(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kCellBias) << 42) |
         (static_cast<std::uint64_t>(y + kCellBias) << 21) |
         static_cast<std::uint64_t>(z + kCellBias);
}

// Fibonacci hashing: the top `bits` bits of the product depend on every bit of the cell. (The
// low bits of a product depend only on the low bits of the factor, i.e. on z and y: every cell
// of a row along x shared one or two buckets, and the bucket scan went quadratic.)
std::uint32_t bucket_of(std::uint64_t cell, int bits) {
  return bits == 0 ? 0u : static_cast<std::uint32_t>((cell * 0x9E3779B97F4A7C15ull) >> (64 - bits));
}

constexpr std::int64_t kBucketsPerChunk = 2048;

// std::floor to an integer without the libm call (finite, in-range x).
std::int64_t floor_to_int(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return i - (x < static_cast<double>(i) ? 1 : 0);
}

bool overlap(const AabbSoa& b, std::uint32_t i, std::uint32_t j) {
  return b.min_x[i] <= b.max_x[j] && b.min_x[j] <= b.max_x[i] && b.min_y[i] <= b.max_y[j] &&
         b.min_y[j] <= b.max_y[i] && b.min_z[i] <= b.max_z[j] && b.min_z[j] <= b.max_z[i];
}

}  // namespace

void UniformGrid::find_pairs(const AabbSoa& b, int threads,
                             std::vector<std::pair<std::uint32_t, std::uint32_t>>* pairs) {
  pairs->clear();
  tests_ = 0;
  const std::size_t n = b.count;
  if (n < 2) return;
  extents_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    extents_[i] = std::max({b.max_x[i] - b.min_x[i], b.max_y[i] - b.min_y[i], b.max_z[i] - b.min_z[i]});
  }
  sorted_extents_ = extents_;
  std::nth_element(sorted_extents_.begin(), sorted_extents_.begin() + n / 2, sorted_extents_.end());
  const double cell = std::max(2.0 * sorted_extents_[n / 2], 1e-6);
  const double inv_cell = 1.0 / cell;

  large_.clear();
  entries_.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    if (extents_[i] > cell) {
      large_.push_back(i);
      continue;
    }
    const auto x0 = floor_to_int(b.min_x[i] * inv_cell);
    const auto y0 = floor_to_int(b.min_y[i] * inv_cell);
    const auto z0 = floor_to_int(b.min_z[i] * inv_cell);
    const auto x1 = floor_to_int(b.max_x[i] * inv_cell);
    const auto y1 = floor_to_int(b.max_y[i] * inv_cell);
    const auto z1 = floor_to_int(b.max_z[i] * inv_cell);
    for (auto x = x0; x <= x1; ++x)
      for (auto y = y0; y <= y1; ++y)
        for (auto z = z0; z <= z1; ++z) entries_.push_back({pack_cell(x, y, z), i, 0});
  }
  std::uint32_t buckets = 1;
  int bits = 0;
  while (buckets < 2 * entries_.size()) {
    buckets <<= 1;
    ++bits;
  }
  bucket_start_.assign(buckets + 1, 0);
  for (Entry& e : entries_) {
    e.bucket = bucket_of(e.cell, bits);
    ++bucket_start_[e.bucket + 1];
  }
  for (std::uint32_t k = 0; k < buckets; ++k) bucket_start_[k + 1] += bucket_start_[k];
  sorted_.resize(entries_.size());
  {
    fill_.assign(bucket_start_.begin(), bucket_start_.end() - 1);
    for (const Entry& e : entries_) sorted_[fill_[e.bucket]++] = e;
  }

  // Buckets in fixed chunks, each with its own output (padded to a cache line): the
  // concatenation in chunk order is the serial order for any thread count, and a thread that
  // is late (the cores are shared) only delays the chunks it has taken.
  const std::int64_t chunks = (static_cast<std::int64_t>(buckets) + kBucketsPerChunk - 1) / kBucketsPerChunk;
  const int nt = static_cast<int>(std::min<std::int64_t>(thread_count(threads), chunks));
  chunk_pairs_.resize(static_cast<std::size_t>(chunks));
  std::uint64_t tests = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) reduction(+ : tests) if (nt > 1)
  for (std::int64_t ch = 0; ch < chunks; ++ch) {
    auto& out = chunk_pairs_[static_cast<std::size_t>(ch)].pairs;
    out.clear();
    // The chunk's entries, bucket after bucket (empty buckets cost nothing).
    const std::int64_t k_end = std::min<std::int64_t>(static_cast<std::int64_t>(buckets), (ch + 1) * kBucketsPerChunk);
    const std::uint32_t s = bucket_start_[ch * kBucketsPerChunk], e = bucket_start_[k_end];
    for (std::uint32_t p = s; p < e; ++p) {
      const Entry& ep = sorted_[p];
      for (std::uint32_t q = p + 1; q < e && sorted_[q].bucket == ep.bucket; ++q) {
        const Entry& eq = sorted_[q];
        if (ep.cell != eq.cell) continue;
        const std::uint32_t i = std::min(ep.body, eq.body), j = std::max(ep.body, eq.body);
        if (b.is_static[i] && b.is_static[j]) continue;
        ++tests;
        if (!overlap(b, i, j)) continue;
        // Report from the cell holding the intersection's minimum corner only.
        const auto cx = floor_to_int(std::max(b.min_x[i], b.min_x[j]) * inv_cell);
        const auto cy = floor_to_int(std::max(b.min_y[i], b.min_y[j]) * inv_cell);
        const auto cz = floor_to_int(std::max(b.min_z[i], b.min_z[j]) * inv_cell);
        if (pack_cell(cx, cy, cz) != ep.cell) continue;
        out.emplace_back(i, j);
      }
    }
  }
  for (const auto& c : chunk_pairs_) pairs->insert(pairs->end(), c.pairs.begin(), c.pairs.end());
  // Large boxes against everything (each large-large pair once).
  for (std::size_t li = 0; li < large_.size(); ++li) {
    const std::uint32_t l = large_[li];
    for (std::uint32_t i = 0; i < n; ++i) {
      if (i == l) continue;
      const bool i_large = extents_[i] > cell;
      if (i_large && i < l) continue;
      if (b.is_static[i] && b.is_static[l]) continue;
      ++tests;
      if (overlap(b, i, l)) pairs->emplace_back(std::min(i, l), std::max(i, l));
    }
  }
  tests_ = tests;
}

}  // namespace frameplan::sim::physics
