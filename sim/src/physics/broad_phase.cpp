#include "frameplan/sim/physics/broad_phase.h"

#include <algorithm>
#include <cmath>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace frameplan::sim::physics {
namespace {

constexpr std::int64_t kCellBias = 1 << 20;

std::uint64_t pack_cell(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kCellBias) << 42) |
         (static_cast<std::uint64_t>(y + kCellBias) << 21) |
         static_cast<std::uint64_t>(z + kCellBias);
}

std::uint32_t bucket_of(std::uint64_t cell, std::uint32_t mask) {
  std::uint64_t h = cell * 0x9E3779B97F4A7C15ull;
  h ^= h >> 29;
  return static_cast<std::uint32_t>(h) & mask;
}

bool overlap(const AabbSoa& b, std::uint32_t i, std::uint32_t j) {
  return b.min_x[i] <= b.max_x[j] && b.min_x[j] <= b.max_x[i] && b.min_y[i] <= b.max_y[j] &&
         b.min_y[j] <= b.max_y[i] && b.min_z[i] <= b.max_z[j] && b.min_z[j] <= b.max_z[i];
}

int thread_count(int threads) {
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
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
  std::vector<double> sorted_extents = extents_;
  std::nth_element(sorted_extents.begin(), sorted_extents.begin() + n / 2, sorted_extents.end());
  const double cell = std::max(2.0 * sorted_extents[n / 2], 1e-6);
  const double inv_cell = 1.0 / cell;

  large_.clear();
  entries_.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    if (extents_[i] > cell) {
      large_.push_back(i);
      continue;
    }
    const auto x0 = static_cast<std::int64_t>(std::floor(b.min_x[i] * inv_cell));
    const auto y0 = static_cast<std::int64_t>(std::floor(b.min_y[i] * inv_cell));
    const auto z0 = static_cast<std::int64_t>(std::floor(b.min_z[i] * inv_cell));
    const auto x1 = static_cast<std::int64_t>(std::floor(b.max_x[i] * inv_cell));
    const auto y1 = static_cast<std::int64_t>(std::floor(b.max_y[i] * inv_cell));
    const auto z1 = static_cast<std::int64_t>(std::floor(b.max_z[i] * inv_cell));
    for (auto x = x0; x <= x1; ++x)
      for (auto y = y0; y <= y1; ++y)
        for (auto z = z0; z <= z1; ++z) entries_.push_back({pack_cell(x, y, z), i});
  }
  std::uint32_t buckets = 1;
  while (buckets < 2 * entries_.size()) buckets <<= 1;
  const std::uint32_t mask = buckets - 1;
  bucket_start_.assign(buckets + 1, 0);
  for (const Entry& e : entries_) ++bucket_start_[bucket_of(e.cell, mask) + 1];
  for (std::uint32_t k = 0; k < buckets; ++k) bucket_start_[k + 1] += bucket_start_[k];
  sorted_.resize(entries_.size());
  {
    std::vector<std::uint32_t> fill(bucket_start_.begin(), bucket_start_.end() - 1);
    for (const Entry& e : entries_) sorted_[fill[bucket_of(e.cell, mask)]++] = e;
  }

  const int nt = thread_count(threads);
  per_thread_.resize(static_cast<std::size_t>(nt));
  std::uint64_t tests = 0;
#pragma omp parallel num_threads(nt) reduction(+ : tests)
  {
#ifdef _OPENMP
    auto& out = per_thread_[static_cast<std::size_t>(omp_get_thread_num())];
#else
    auto& out = per_thread_[0];
#endif
    out.clear();
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(buckets); ++k) {
      const std::uint32_t s = bucket_start_[k], e = bucket_start_[k + 1];
      for (std::uint32_t p = s; p < e; ++p) {
        for (std::uint32_t q = p + 1; q < e; ++q) {
          const Entry& ep = sorted_[p];
          const Entry& eq = sorted_[q];
          if (ep.cell != eq.cell) continue;
          const std::uint32_t i = std::min(ep.body, eq.body), j = std::max(ep.body, eq.body);
          if (b.is_static[i] && b.is_static[j]) continue;
          ++tests;
          if (!overlap(b, i, j)) continue;
          // Report from the cell holding the intersection's minimum corner only.
          const auto cx = static_cast<std::int64_t>(std::floor(std::max(b.min_x[i], b.min_x[j]) * inv_cell));
          const auto cy = static_cast<std::int64_t>(std::floor(std::max(b.min_y[i], b.min_y[j]) * inv_cell));
          const auto cz = static_cast<std::int64_t>(std::floor(std::max(b.min_z[i], b.min_z[j]) * inv_cell));
          if (pack_cell(cx, cy, cz) != ep.cell) continue;
          out.emplace_back(i, j);
        }
      }
    }
  }
  for (auto& v : per_thread_) pairs->insert(pairs->end(), v.begin(), v.end());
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
  tests_ = tests + 0;
}

}  // namespace frameplan::sim::physics
