#pragma once

// A small 8-bit RGB raster with the drawing the map pictures need, and PNG files (libpng).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace burrow::io {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;

  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// Pixel (x, y): x to the right, y down, (0, 0) the top-left pixel; stored row by row, three
/// bytes (r, g, b) a pixel. Drawing is clipped: the parts of a shape outside the image are
/// ignored, so shapes may cross the border.
class RgbImage {
 public:
  RgbImage() = default;
  /// Throws std::invalid_argument for negative sizes.
  RgbImage(int width, int height, Rgb fill = {});

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0 || height_ == 0; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  /// Throws std::out_of_range outside the image.
  Rgb at(int x, int y) const;
  /// Unchecked: (x, y) must be inside.
  void put(int x, int y, Rgb c) {
    std::uint8_t* p = &pixels_[offset(x, y)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  /// Clipped: outside the image nothing happens.
  void set(int x, int y, Rgb c) {
    if (contains(x, y)) put(x, y, c);
  }
  /// old + alpha (c - old) per channel, rounded; alpha is clamped to [0, 1]. Clipped.
  void blend(int x, int y, Rgb c, double alpha);

  /// Bresenham line including both end points. Only the part inside the image is walked, so a
  /// line with far-away end points costs what its visible part costs.
  void draw_line(int x0, int y0, int x1, int y1, Rgb c);
  /// Every pixel whose centre (x, y) lies within `radius` of (cx, cy).
  void fill_circle(double cx, double cy, double radius, Rgb c);
  void fill(Rgb c);

  const std::vector<std::uint8_t>& pixels() const { return pixels_; }
  std::uint8_t* data() { return pixels_.data(); }

  friend bool operator==(const RgbImage&, const RgbImage&) = default;

 private:
  std::size_t offset(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
            static_cast<std::size_t>(x)) *
           3;
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> pixels_;
};

/// 16-bit greyscale samples (depth images), row by row, top row first.
struct Gray16Image {
  int width = 0;
  int height = 0;
  int bit_depth = 16;  ///< as stored in the file; samples are the stored values, not rescaled
  std::vector<std::uint16_t> data;  ///< width * height, (x, y) at y * width + x

  friend bool operator==(const Gray16Image&, const Gray16Image&) = default;
};

/// Writers: atomic (temporary file renamed into place), errors (std::runtime_error) name the
/// file. An empty image cannot be a PNG and is rejected with std::invalid_argument.
void write_png(const std::filesystem::path& path, const RgbImage& image);
void write_png_gray16(const std::filesystem::path& path, const Gray16Image& image);

/// Readers: throw FormatError (io/npy.h) naming the file for anything that is not a complete,
/// valid PNG (missing file, bad signature, truncated data, bad CRC, an image larger than its
/// compressed data could possibly hold).
/// Any PNG, converted to 8-bit RGB (palette expanded, grey replicated, alpha dropped, 16 bits
/// reduced to 8).
RgbImage read_png_rgb(const std::filesystem::path& path);
/// Greyscale PNGs only (no alpha, no colour: those are errors, not conversions); 1-16 bit.
Gray16Image read_png_gray16(const std::filesystem::path& path);

}  // namespace burrow::io
