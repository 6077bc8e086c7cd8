#include "frameplan/render/image_metrics.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace frameplan::render {
namespace {

std::string size_text(const Image& image) {
  return std::to_string(image.width) + "x" + std::to_string(image.height);
}

void check_pair(const Image& a, const Image& b, const char* metric) {
  for (const Image* image : {&a, &b}) {
    if (image->width <= 0 || image->height <= 0) {
      throw std::invalid_argument(std::string(metric) + ": expected a non-empty image, got " + size_text(*image));
    }
    const std::size_t expected = static_cast<std::size_t>(image->width) * static_cast<std::size_t>(image->height) * 4;
    if (image->rgba.size() != expected) {
      throw std::invalid_argument(std::string(metric) + ": a " + size_text(*image) + " image needs " +
                                  std::to_string(expected) + " RGBA bytes, got " +
                                  std::to_string(image->rgba.size()));
    }
  }
  if (a.width != b.width || a.height != b.height) {
    throw std::invalid_argument(std::string(metric) + ": images differ in size: " + size_text(a) + " vs " +
                                size_text(b));
  }
}

std::vector<double> luma(const Image& image) {
  std::vector<double> y(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height));
  for (std::size_t i = 0; i < y.size(); ++i) {
    const std::uint8_t* p = image.rgba.data() + i * 4;
    y[i] = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
  }
  return y;
}

std::array<double, kSsimWindow> gaussian_1d() {
  constexpr double kSigma = 1.5;
  std::array<double, kSsimWindow> w{};
  double sum = 0;
  for (int i = 0; i < kSsimWindow; ++i) {
    const double x = i - kSsimWindow / 2;
    w[static_cast<std::size_t>(i)] = std::exp(-x * x / (2 * kSigma * kSigma));
    sum += w[static_cast<std::size_t>(i)];
  }
  for (double& v : w) v /= sum;
  return w;
}

// Separable gaussian filter keeping only the positions where the window fits ("valid").
std::vector<double> filter_valid(const std::vector<double>& in, int width, int height,
                                 const std::array<double, kSsimWindow>& w) {
  const int out_w = width - kSsimWindow + 1;
  const int out_h = height - kSsimWindow + 1;
  std::vector<double> rows(static_cast<std::size_t>(out_w) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < out_w; ++x) {
      double s = 0;
      for (int k = 0; k < kSsimWindow; ++k) {
        s += w[static_cast<std::size_t>(k)] * in[static_cast<std::size_t>(y) * width + x + k];
      }
      rows[static_cast<std::size_t>(y) * out_w + x] = s;
    }
  }
  std::vector<double> out(static_cast<std::size_t>(out_w) * static_cast<std::size_t>(out_h));
  for (int y = 0; y < out_h; ++y) {
    for (int x = 0; x < out_w; ++x) {
      double s = 0;
      for (int k = 0; k < kSsimWindow; ++k) {
        s += w[static_cast<std::size_t>(k)] * rows[static_cast<std::size_t>(y + k) * out_w + x];
      }
      out[static_cast<std::size_t>(y) * out_w + x] = s;
    }
  }
  return out;
}

}  // namespace

double psnr(const Image& a, const Image& b) {
  check_pair(a, b, "psnr");
  double sum = 0;
  const std::size_t pixels = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
  for (std::size_t i = 0; i < pixels; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a.rgba[i * 4 + c]) - static_cast<double>(b.rgba[i * 4 + c]);
      sum += d * d;
    }
  }
  if (sum == 0) return std::numeric_limits<double>::infinity();
  const double mse = sum / (static_cast<double>(pixels) * 3.0);
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

double ssim(const Image& a, const Image& b) {
  check_pair(a, b, "ssim");
  if (a.width < kSsimWindow || a.height < kSsimWindow) {
    throw std::invalid_argument("ssim: expected images of at least " + std::to_string(kSsimWindow) + "x" +
                                std::to_string(kSsimWindow) + " (the gaussian window), got " + size_text(a));
  }
  constexpr double kL = 255.0;
  constexpr double kC1 = (0.01 * kL) * (0.01 * kL);
  constexpr double kC2 = (0.03 * kL) * (0.03 * kL);
  const auto w = gaussian_1d();
  const std::vector<double> x = luma(a);
  const std::vector<double> y = luma(b);
  std::vector<double> xx(x.size()), yy(x.size()), xy(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    xx[i] = x[i] * x[i];
    yy[i] = y[i] * y[i];
    xy[i] = x[i] * y[i];
  }
  const auto mu_x = filter_valid(x, a.width, a.height, w);
  const auto mu_y = filter_valid(y, a.width, a.height, w);
  const auto e_xx = filter_valid(xx, a.width, a.height, w);
  const auto e_yy = filter_valid(yy, a.width, a.height, w);
  const auto e_xy = filter_valid(xy, a.width, a.height, w);
  double total = 0;
  for (std::size_t i = 0; i < mu_x.size(); ++i) {
    const double mx = mu_x[i], my = mu_y[i];
    const double var_x = e_xx[i] - mx * mx;
    const double var_y = e_yy[i] - my * my;
    const double cov = e_xy[i] - mx * my;
    total += ((2 * mx * my + kC1) * (2 * cov + kC2)) / ((mx * mx + my * my + kC1) * (var_x + var_y + kC2));
  }
  return total / static_cast<double>(mu_x.size());
}

}  // namespace frameplan::render
