// PSNR and SSIM (the quality groupings' accuracy tables): identical images, analytic values for
// constant offsets, symmetry, and clear errors for mismatched sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "frameplan/render/image_metrics.h"

namespace frameplan::render {
namespace {

Image make_image(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  Image image{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 4)};
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    image.rgba[i] = r;
    image.rgba[i + 1] = g;
    image.rgba[i + 2] = b;
    image.rgba[i + 3] = 255;
  }
  return image;
}

// A smooth pattern with structure (so SSIM's variance terms are not zero), in [40, 200].
Image pattern(int w, int h) {
  Image image = make_image(w, h, 0, 0, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto v = static_cast<std::uint8_t>(120 + 80 * std::sin(0.3 * x) * std::cos(0.23 * y));
      std::uint8_t* p = image.rgba.data() + (static_cast<std::size_t>(y) * w + x) * 4;
      p[0] = v;
      p[1] = static_cast<std::uint8_t>(255 - v);
      p[2] = static_cast<std::uint8_t>(v / 2 + 30);
    }
  }
  return image;
}

// Deterministic noise in [-amplitude, amplitude] added to every channel.
Image add_noise(const Image& in, int amplitude, std::uint32_t seed) {
  Image out = in;
  std::uint32_t state = seed;
  for (std::size_t i = 0; i < out.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    state = state * 1664525u + 1013904223u;
    const int noise = static_cast<int>((state >> 16) % static_cast<std::uint32_t>(2 * amplitude + 1)) - amplitude;
    out.rgba[i] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(out.rgba[i]) + noise, 0, 255));
  }
  return out;
}

TEST(ImageMetrics, IdenticalImagesGiveInfinitePsnrAndSsimOne) {
  const Image a = pattern(64, 48);
  EXPECT_EQ(psnr(a, a), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);
}

TEST(ImageMetrics, PsnrOfAConstantOffsetIsAnalytic) {
  const Image a = make_image(32, 16, 100, 50, 200);
  const Image b = make_image(32, 16, 110, 60, 210);
  // MSE = 10^2 on every channel: PSNR = 20 log10(255 / 10).
  EXPECT_NEAR(psnr(a, b), 20.0 * std::log10(255.0 / 10.0), 1e-9);
  // One channel off by 10: MSE = 100 / 3.
  const Image c = make_image(32, 16, 110, 50, 200);
  EXPECT_NEAR(psnr(a, c), 10.0 * std::log10(255.0 * 255.0 * 3.0 / 100.0), 1e-9);
  // Alpha is ignored.
  Image d = a;
  for (std::size_t i = 3; i < d.rgba.size(); i += 4) d.rgba[i] = 0;
  EXPECT_EQ(psnr(a, d), std::numeric_limits<double>::infinity());
}

TEST(ImageMetrics, SsimOfConstantImagesIsTheLuminanceTerm) {
  // Gray 100 vs 110: variances are 0, so SSIM = (2 mu_x mu_y + C1) / (mu_x^2 + mu_y^2 + C1).
  const Image a = make_image(20, 20, 100, 100, 100);
  const Image b = make_image(20, 20, 110, 110, 110);
  const double c1 = (0.01 * 255) * (0.01 * 255);
  const double expected = (2.0 * 100 * 110 + c1) / (100.0 * 100 + 110.0 * 110 + c1);
  EXPECT_NEAR(ssim(a, b), expected, 1e-9);
}

TEST(ImageMetrics, SsimIsSymmetricAndBelowOneForNoise) {
  const Image a = pattern(80, 60);
  const Image light = add_noise(a, 6, 1);
  const Image heavy = add_noise(a, 40, 2);
  const double s_light = ssim(a, light);
  EXPECT_NEAR(s_light, ssim(light, a), 1e-12);
  EXPECT_LT(s_light, 1.0);
  EXPECT_GT(s_light, 0.5);
  const double s_heavy = ssim(a, heavy);
  EXPECT_LT(s_heavy, s_light);
  EXPECT_GT(psnr(a, light), psnr(a, heavy));
  EXPECT_NEAR(psnr(a, heavy), psnr(heavy, a), 1e-12);
}

TEST(ImageMetrics, MismatchedOrTooSmallImagesAreRejected) {
  const Image a = make_image(64, 48, 1, 2, 3);
  const Image b = make_image(32, 48, 1, 2, 3);
  for (auto metric : {&psnr, &ssim}) {
    try {
      metric(a, b);
      FAIL() << "expected invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("64x48 vs 32x48"), std::string::npos) << e.what();
    }
  }
  const Image tiny = make_image(10, 10, 0, 0, 0);
  EXPECT_THROW(ssim(tiny, tiny), std::invalid_argument);
  EXPECT_EQ(psnr(tiny, tiny), std::numeric_limits<double>::infinity());
  Image broken = make_image(4, 4, 0, 0, 0);
  broken.rgba.resize(7);
  EXPECT_THROW(psnr(broken, broken), std::invalid_argument);
  EXPECT_THROW(psnr(Image{}, Image{}), std::invalid_argument);
}

}  // namespace
}  // namespace frameplan::render
