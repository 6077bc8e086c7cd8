// McCool 2000's edge detection on a depth map (mccool.cpp): which 2x2 texel cells of a
// cube-map face are continuous occluder surface (every texel holds an occluder and their
// distances differ by less than `slope_texels` texel footprints), so that the shadow
// volume is reconstructed from the cells, and their boundary edges (the detected depth
// edges) become its sides.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace frameplan::render {

// A texel at or beyond kNoOccluder holds no caster.
inline constexpr float kNoOccluder = 1.0e29f;

// `face`: size x size distances, row-major. `cells` gets (size-1)^2 bytes, 1 where the
// cell is continuous. Returns the number of boundary edges (cell edges between a
// continuous cell and one that is not, or the face's border).
std::int64_t detect_depth_edges(std::span<const float> face, int size, float slope_texels,
                                std::vector<std::uint8_t>& cells);

}  // namespace frameplan::render
