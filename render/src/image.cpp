#include "frameplan/render/image.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

namespace frameplan::render {

void write_png(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4) {
    throw std::runtime_error(path + ": no image to write");
  }
  if (!stbi_write_png(path.c_str(), image.width, image.height, 4, image.rgba.data(),
                      image.width * 4)) {
    throw std::runtime_error(path + ": cannot write the PNG file");
  }
}

Image read_png(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (data == nullptr) {
    throw std::runtime_error(path + ": cannot read the PNG file (" + stbi_failure_reason() + ")");
  }
  Image image;
  image.width = w;
  image.height = h;
  image.rgba.assign(data, data + static_cast<std::size_t>(w) * h * 4);
  stbi_image_free(data);
  return image;
}

ImageDiff compare_images(const Image& a, const Image& b, int slack) {
  ImageDiff d;
  d.same_size = a.width == b.width && a.height == b.height && a.rgba.size() == b.rgba.size();
  if (!d.same_size) {
    d.max_channel_diff = 255;
    d.differing_share = 1.0;
    return d;
  }
  std::size_t differing = 0;
  const std::size_t pixels = a.rgba.size() / 4;
  for (std::size_t p = 0; p < pixels; ++p) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      worst = std::max(worst, std::abs(int{a.rgba[p * 4 + c]} - int{b.rgba[p * 4 + c]}));
    }
    d.max_channel_diff = std::max(d.max_channel_diff, worst);
    if (worst > slack) ++differing;
  }
  d.differing_share = pixels == 0 ? 0.0 : static_cast<double>(differing) / pixels;
  return d;
}

}  // namespace frameplan::render
