// Image: an RGBA8 frame, top row first, and the comparisons golden-image tests use.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace frameplan::render {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4, top row first
};

// Writes a PNG (stb_image_write); throws std::runtime_error naming the file on failure.
void write_png(const Image& image, const std::string& path);
// Reads a PNG (stb_image); throws std::runtime_error naming the file on failure.
Image read_png(const std::string& path);

struct ImageDiff {
  bool same_size = false;
  int max_channel_diff = 0;     // largest |a - b| over all channels
  double differing_share = 0;   // share of pixels with any channel differing by more than `slack`
};
// `slack`: channel differences up to it do not count a pixel as differing.
ImageDiff compare_images(const Image& a, const Image& b, int slack = 0);

}  // namespace frameplan::render
