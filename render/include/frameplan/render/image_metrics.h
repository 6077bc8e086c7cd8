// Image quality metrics between two RGBA8 images of the same size (for "what
// accuracy costs in time": each grouping against the highest of its subsystem).
// Alpha is ignored by both.
#pragma once

#include "frameplan/render/image.h"

namespace frameplan::render {

// Peak signal-to-noise ratio in dB over the R, G and B channels, peak 255:
//   PSNR = 10 log10(255^2 / MSE), MSE = mean over pixels and the 3 channels of (a - b)^2.
// Identical images (MSE 0) give +infinity (std::numeric_limits<double>::infinity()).
// Throws std::invalid_argument when the sizes differ, an image is empty, or a pixel
// buffer is not width * height * 4 bytes.
double psnr(const Image& a, const Image& b);

// Structural similarity (Wang, Bovik, Sheikh, Simoncelli 2004) on luma
// Y = 0.299 R + 0.587 G + 0.114 B (BT.601, in [0, 255]), with the paper's constants
// K1 = 0.01, K2 = 0.03, L = 255 (C1 = (K1 L)^2, C2 = (K2 L)^2) and its 11x11 circular
// gaussian window, sigma 1.5, normalised to sum 1. The result is the mean SSIM over every
// window position wholly inside the image (no padding), in [-1, 1]; 1 for identical
// images. Symmetric in a and b. Throws std::invalid_argument as psnr does, and when
// either dimension is below 11 (the window).
double ssim(const Image& a, const Image& b);

inline constexpr int kSsimWindow = 11;

}  // namespace frameplan::render
