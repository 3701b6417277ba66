#include "burrow/io/map_render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace burrow::io {
namespace {

// Nine stops of a viridis-like ramp (sRGB), linearly interpolated.
constexpr Rgb kRamp[] = {
    {68, 1, 84},    {71, 45, 123}, {59, 82, 139},  {44, 114, 142}, {33, 145, 140},
    {39, 173, 129}, {92, 200, 99}, {170, 220, 50}, {253, 231, 37},
};

std::size_t ceil_div(std::size_t a, std::size_t b) {
  return (a + b - 1) / b;
}

// Rounds a value in [0, 255] to the nearest integer (halves up). Not std::lround, which is a
// library call that costs more than the rest of the per-pixel work.
std::uint8_t to_u8(double v) {
  return static_cast<std::uint8_t>(v + 0.5);
}

// Mean known height of each k x k block, still in map_export's [r][c] = (i, j) order (the
// picture's flip of j happens when pixels are written); NaN = unknown.
std::vector<float> downsample(const MapLayers& layers, std::size_t k, std::size_t rows,
                              std::size_t cols) {
  std::vector<double> sum(rows * cols, 0.0);
  std::vector<std::uint32_t> count(rows * cols, 0);
  for (std::size_t r = 0; r < layers.rows; ++r) {
    const float* src = layers.height.data() + r * layers.cols;
    double* s = sum.data() + (r / k) * cols;
    std::uint32_t* n = count.data() + (r / k) * cols;
    // Block by block, so the inner loop has no division.
    for (std::size_t cb = 0, c0 = 0; cb < cols; ++cb, c0 += k) {
      const std::size_t c1 = std::min(c0 + k, layers.cols);
      for (std::size_t c = c0; c < c1; ++c) {
        if (std::isfinite(src[c])) {
          s[cb] += src[c];
          ++n[cb];
        }
      }
    }
  }
  std::vector<float> h(rows * cols);
  for (std::size_t q = 0; q < h.size(); ++q) {
    h[q] = count[q] > 0 ? static_cast<float>(sum[q] / count[q])
                        : std::numeric_limits<float>::quiet_NaN();
  }
  return h;
}

}  // namespace

int cells_per_pixel_to_fit(std::size_t rows, std::size_t cols, int max_pixels) {
  if (max_pixels < 1) throw std::invalid_argument("cells_per_pixel_to_fit: max_pixels < 1");
  const std::size_t longest = std::max(rows, cols);
  return static_cast<int>(
      std::max<std::size_t>(1, ceil_div(longest, static_cast<std::size_t>(max_pixels))));
}

Rgb height_colour(double t) {
  constexpr int kStops = static_cast<int>(std::size(kRamp));
  if (std::isnan(t)) t = 0.0;
  const double x = std::clamp(t, 0.0, 1.0) * (kStops - 1);
  const int k = std::min(static_cast<int>(x), kStops - 2);
  const double f = x - k;
  auto mix = [f](std::uint8_t a, std::uint8_t b) { return to_u8(a + f * (b - a)); };
  return {mix(kRamp[k].r, kRamp[k + 1].r), mix(kRamp[k].g, kRamp[k + 1].g),
          mix(kRamp[k].b, kRamp[k + 1].b)};
}

RgbImage render_hillshade(const MapLayers& layers, const RenderOptions& options) {
  if (options.pixels_per_cell < 1 || options.cells_per_pixel < 1) {
    throw std::invalid_argument(
        "render_hillshade: pixels_per_cell and cells_per_pixel must be >= 1");
  }
  const auto k = static_cast<std::size_t>(options.cells_per_pixel);
  const auto p = static_cast<std::size_t>(options.pixels_per_cell);
  const std::size_t rows = ceil_div(layers.rows, k);  // along i: picture x
  const std::size_t cols = ceil_div(layers.cols, k);  // along j: picture y, flipped
  constexpr std::size_t kMaxPixels = std::size_t{1} << 28;
  if (rows * p > kMaxPixels || cols * p > kMaxPixels || rows * cols * p * p > kMaxPixels) {
    throw std::length_error("render_hillshade: a " + std::to_string(rows * p) + " x " +
                            std::to_string(cols * p) +
                            " picture is too large; raise cells_per_pixel");
  }
  RgbImage image(static_cast<int>(rows * p), static_cast<int>(cols * p), options.unknown);
  if (rows == 0 || cols == 0) return image;

  std::vector<float> coarse;
  if (k > 1) coarse = downsample(layers, k, rows, cols);
  const float* h = k > 1 ? coarse.data() : layers.height.data();
  const std::size_t n = rows * cols;

  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (std::size_t q = 0; q < n; ++q) {
    if (std::isfinite(h[q])) {
      lo = std::min(lo, static_cast<double>(h[q]));
      hi = std::max(hi, static_cast<double>(h[q]));
    }
  }
  if (options.min_height) lo = *options.min_height;
  if (options.max_height) hi = *options.max_height;
  const double span = hi - lo;

  // Sun vector in the map frame (x = i, y = j, z up); azimuth clockwise from +y.
  const double az = options.sun_azimuth_deg * std::numbers::pi / 180.0;
  const double alt = options.sun_altitude_deg * std::numbers::pi / 180.0;
  const double sx = std::cos(alt) * std::sin(az);
  const double sy = std::cos(alt) * std::cos(az);
  const double sz = std::sin(alt);
  const double spacing = layers.resolution * static_cast<double>(k);
  const double ambient = std::clamp(options.ambient, 0.0, 1.0);

  auto known = [&](std::size_t r, std::size_t c) { return std::isfinite(h[r * cols + c]); };
  // Slope along one axis from the neighbours that are known: central difference when both are,
  // one-sided when only one is, flat when neither is.
  auto slope = [&](bool has_lo, float v_lo, float v, bool has_hi, float v_hi) {
    if (has_lo && has_hi) return (static_cast<double>(v_hi) - v_lo) / (2.0 * spacing);
    if (has_hi) return (static_cast<double>(v_hi) - v) / spacing;
    if (has_lo) return (static_cast<double>(v) - v_lo) / spacing;
    return 0.0;
  };

  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const float v = h[r * cols + c];
      if (!std::isfinite(v)) continue;
      const bool xl = r > 0 && known(r - 1, c);
      const bool xh = r + 1 < rows && known(r + 1, c);
      const bool yl = c > 0 && known(r, c - 1);
      const bool yh = c + 1 < cols && known(r, c + 1);
      const double dzdx = options.z_factor * slope(xl, xl ? h[(r - 1) * cols + c] : 0.0f, v, xh,
                                                   xh ? h[(r + 1) * cols + c] : 0.0f);
      const double dzdy = options.z_factor * slope(yl, yl ? h[r * cols + c - 1] : 0.0f, v, yh,
                                                   yh ? h[r * cols + c + 1] : 0.0f);
      // Surface normal (-dz/dx, -dz/dy, 1), normalised, against the sun.
      const double lit =
          std::max(0.0, (-dzdx * sx - dzdy * sy + sz) / std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0));
      const double shade = ambient + (1.0 - ambient) * lit;
      const double t = span > 0.0 ? (v - lo) / span : 0.5;
      const Rgb base = height_colour(t);
      const Rgb colour{to_u8(base.r * shade), to_u8(base.g * shade), to_u8(base.b * shade)};
      const int x0 = static_cast<int>(r * p);
      const int y0 = static_cast<int>((cols - 1 - c) * p);
      for (std::size_t dy = 0; dy < p; ++dy) {
        for (std::size_t dx = 0; dx < p; ++dx) {
          image.put(x0 + static_cast<int>(dx), y0 + static_cast<int>(dy), colour);
        }
      }
    }
  }
  return image;
}

}  // namespace burrow::io
