#include "burrow/io/png_image.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "burrow/io/atomic_file.h"
#include "burrow/io/npy.h"

namespace burrow::io {

// ---------------------------------------------------------------------------------------------
// RgbImage

RgbImage::RgbImage(int width, int height, Rgb fill_colour) : width_(width), height_(height) {
  if (width < 0 || height < 0) {
    throw std::invalid_argument("RgbImage: negative size " + std::to_string(width) + " x " +
                                std::to_string(height));
  }
  pixels_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
  fill(fill_colour);
}

Rgb RgbImage::at(int x, int y) const {
  if (!contains(x, y)) {
    throw std::out_of_range("RgbImage::at(" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside " + std::to_string(width_) + " x " +
                            std::to_string(height_));
  }
  const std::uint8_t* p = &pixels_[offset(x, y)];
  return {p[0], p[1], p[2]};
}

void RgbImage::fill(Rgb c) {
  for (std::size_t k = 0; k < pixels_.size(); k += 3) {
    pixels_[k] = c.r;
    pixels_[k + 1] = c.g;
    pixels_[k + 2] = c.b;
  }
}

void RgbImage::blend(int x, int y, Rgb c, double alpha) {
  if (!contains(x, y)) return;
  const double a = std::isnan(alpha) ? 0.0 : std::clamp(alpha, 0.0, 1.0);
  std::uint8_t* p = &pixels_[offset(x, y)];
  const std::uint8_t src[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k) {
    const double v = p[k] + a * (src[k] - p[k]);
    p[k] = static_cast<std::uint8_t>(std::lround(v));
  }
}

void RgbImage::draw_line(int x0, int y0, int x1, int y1, Rgb c) {
  if (empty()) return;
  // Walk the major axis; the minor coordinate after k steps is, in closed form,
  //   minor0 + s * floor((2 k d_minor + d_major) / (2 d_major))
  // (the midpoint rule Bresenham's error term computes incrementally). The closed form lets the
  // walk start at the first step inside the image instead of at the end point.
  __extension__ using Wide = __int128;
  const std::int64_t dx = std::int64_t{x1} - x0;
  const std::int64_t dy = std::int64_t{y1} - y0;
  const bool x_major = std::abs(dx) >= std::abs(dy);
  const std::int64_t major0 = x_major ? x0 : y0;
  const std::int64_t minor0 = x_major ? y0 : x0;
  const std::int64_t d_major = std::abs(x_major ? dx : dy);
  const std::int64_t d_minor = std::abs(x_major ? dy : dx);
  const std::int64_t s_major = (x_major ? dx : dy) < 0 ? -1 : 1;
  const std::int64_t s_minor = (x_major ? dy : dx) < 0 ? -1 : 1;
  const std::int64_t extent = x_major ? width_ : height_;

  // Steps k in [0, d_major] whose major coordinate major0 + s_major k lies in [0, extent).
  std::int64_t k_lo = 0, k_hi = d_major;
  if (s_major > 0) {
    k_lo = std::max(k_lo, -major0);
    k_hi = std::min(k_hi, extent - 1 - major0);
  } else {
    k_lo = std::max(k_lo, major0 - (extent - 1));
    k_hi = std::min(k_hi, major0);
  }
  if (k_lo > k_hi) return;

  if (d_major == 0) {
    set(x0, y0, c);
    return;
  }
  const Wide den = Wide{2} * d_major;
  const Wide num = Wide{2} * k_lo * d_minor + d_major;
  std::int64_t q = static_cast<std::int64_t>(num / den);
  std::int64_t rem = static_cast<std::int64_t>(num % den);
  const std::int64_t step = 2 * d_minor;
  const std::int64_t wrap = 2 * d_major;
  for (std::int64_t k = k_lo; k <= k_hi; ++k) {
    const std::int64_t major = major0 + s_major * k;
    const std::int64_t minor = minor0 + s_minor * q;
    const std::int64_t x = x_major ? major : minor;
    const std::int64_t y = x_major ? minor : major;
    if (x >= 0 && y >= 0 && x < width_ && y < height_) {
      put(static_cast<int>(x), static_cast<int>(y), c);
    }
    rem += step;
    if (rem >= wrap) {  // d_minor <= d_major, so at most one wrap per step
      rem -= wrap;
      ++q;
    }
  }
}

void RgbImage::fill_circle(double cx, double cy, double radius, Rgb c) {
  if (empty() || !std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(radius) ||
      radius < 0.0) {
    return;
  }
  const double r2 = radius * radius;
  auto inside = [&](double x, double y) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r2; };
  const double y_lo = std::max(0.0, std::ceil(cy - radius));
  const double y_hi = std::min(height_ - 1.0, std::floor(cy + radius));
  for (double yd = y_lo; yd <= y_hi; yd += 1.0) {
    const double half = std::sqrt(std::max(0.0, r2 - (yd - cy) * (yd - cy)));
    double x_lo = std::ceil(cx - half);
    double x_hi = std::floor(cx + half);
    // sqrt rounding can put an end one pixel off the exact predicate; fix it up.
    while (inside(x_lo - 1.0, yd)) x_lo -= 1.0;
    while (x_lo <= x_hi && !inside(x_lo, yd)) x_lo += 1.0;
    while (inside(x_hi + 1.0, yd)) x_hi += 1.0;
    while (x_hi >= x_lo && !inside(x_hi, yd)) x_hi -= 1.0;
    x_lo = std::max(x_lo, 0.0);
    x_hi = std::min(x_hi, width_ - 1.0);
    const int y = static_cast<int>(yd);
    for (int x = static_cast<int>(x_lo); x <= static_cast<int>(x_hi) && x_lo <= x_hi; ++x) {
      put(x, y, c);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// PNG files. libpng reports errors by longjmp; the code between setjmp and the end of each
// libpng session below holds no C++ object whose destructor the jump could skip, and callbacks
// never let an exception cross libpng's C frames.

namespace {

struct PngSession {
  char message[256] = "unknown libpng error";
};

void on_png_error(png_structp png, png_const_charp msg) {
  auto* s = static_cast<PngSession*>(png_get_error_ptr(png));
  std::snprintf(s->message, sizeof(s->message), "%s", msg != nullptr ? msg : "libpng error");
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // warnings (ancillary chunks) are harmless

void write_to_vector(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    out->insert(out->end(), data, data + n);
  } catch (...) {
    ok = false;
  }
  // Outside the catch block: a longjmp out of a handler would skip the exception's cleanup.
  if (!ok) png_error(png, "out of memory");
}

void flush_nothing(png_structp) {}

// Everything a libpng session changes lives here, owned by the caller of the function that
// calls setjmp: locals of that function changed after setjmp would be indeterminate after the
// longjmp.
struct EncodeState {
  PngSession session;
  std::vector<png_bytep> rows;
  std::vector<std::uint8_t> out;
};

// Encodes rows of `row_bytes` each into state.out; false on error (state.session.message).
bool encode_png(const std::uint8_t* pixels, int width, int height, std::size_t row_bytes,
                int colour_type, int bit_depth, bool swap16, EncodeState& state) {
  state.rows.resize(static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < state.rows.size(); ++y) {
    state.rows[y] = const_cast<png_bytep>(pixels + row_bytes * y);
  }
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state.session, on_png_error, on_png_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &state.out, write_to_vector, flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // Level 3 compresses map pictures nearly as well as the default 6 at about half the time.
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  if (swap16) png_set_swap(png);  // our samples are little-endian, PNG's are big-endian
  png_write_image(png, state.rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

void check_writable_size(const std::filesystem::path& path, int width, int height,
                         const char* what) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument(std::string(what) + ": cannot write '" + path.string() +
                                "': a PNG needs at least one pixel, the image is " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
}

void write_encoded(const std::filesystem::path& path, bool ok, const EncodeState& state,
                   const char* what) {
  if (!ok) {
    throw std::runtime_error(std::string(what) + ": cannot write '" + path.string() +
                             "': " + state.session.message);
  }
  write_file_atomically(path, state.out.data(), state.out.size(), what);
}

[[noreturn]] void read_fail(const std::filesystem::path& path, const char* what,
                            const std::string& problem) {
  throw FormatError(std::string(what) + ": '" + path.string() + "': " + problem);
}

std::vector<std::uint8_t> read_whole_file(const std::filesystem::path& path, const char* what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found)
    read_fail(path, what, "file not found");
  if (status.type() != std::filesystem::file_type::regular) {
    read_fail(path, what, "not a regular file");
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) read_fail(path, what, "cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) read_fail(path, what, "cannot determine the size");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (in.gcount() != size) read_fail(path, what, "read error");
  return bytes;
}

struct MemoryReader {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos;
};

void read_from_memory(png_structp png, png_bytep dst, png_size_t n) {
  auto* r = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (n > r->size - r->pos) png_error(png, "file is truncated");
  std::memcpy(dst, r->data + r->pos, n);
  r->pos += n;
}

enum class Target { kRgb8, kGray };

struct Decoded {
  int width = 0;
  int height = 0;
  int bit_depth = 0;  // as stored in the file
  std::vector<std::uint8_t> bytes;
};

// Deflate cannot compress by more than about 1032:1, so an image whose pixels would need more
// than this many times the file's size is lying about its dimensions (a decompression bomb);
// rejecting it up front keeps a tiny file from making us allocate gigabytes.
constexpr std::uint64_t kMaxInflation = 1100;

struct DecodeState {
  PngSession session;
  MemoryReader reader{};
  std::vector<png_bytep> rows;
  Decoded out;
};

// Decodes into state.out; false on error (state.session.message).
bool decode_png(Target target, DecodeState& state) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &state.session, on_png_error, on_png_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &state.reader, read_from_memory);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int colour_type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (target == Target::kGray && colour_type != PNG_COLOR_TYPE_GRAY) {
    std::snprintf(state.session.message, sizeof(state.session.message),
                  "expected a greyscale PNG without alpha, got colour type %d", colour_type);
    png_longjmp(png, 1);
  }
  if (target == Target::kRgb8) {
    png_set_expand(png);  // palette -> RGB, grey < 8 bits -> 8, tRNS -> alpha
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    png_set_gray_to_rgb(png);
  } else {
    if (depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (depth == 16) png_set_swap(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  const std::uint64_t raw = static_cast<std::uint64_t>(height) * (row_bytes + 1);
  if (raw > kMaxInflation * state.reader.size + 65536) {
    std::snprintf(state.session.message, sizeof(state.session.message),
                  "header claims %u x %u pixels, more than %zu bytes of compressed data can hold",
                  static_cast<unsigned>(width), static_cast<unsigned>(height), state.reader.size);
    png_longjmp(png, 1);
  }
  bool allocated = true;
  try {
    state.out.bytes.resize(row_bytes * height);
    state.rows.resize(height);
  } catch (const std::bad_alloc&) {
    allocated = false;
  }
  if (!allocated) png_error(png, "out of memory");
  state.out.width = static_cast<int>(width);
  state.out.height = static_cast<int>(height);
  state.out.bit_depth = depth;
  for (png_uint_32 y = 0; y < height; ++y) state.rows[y] = state.out.bytes.data() + row_bytes * y;
  png_read_image(png, state.rows.data());
  png_read_end(png, nullptr);  // reads up to IEND, so a file cut after the pixels is caught
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

Decoded read_png_file(const std::filesystem::path& path, Target target, const char* what) {
  const std::vector<std::uint8_t> file = read_whole_file(path, what);
  if (file.size() < 8 || png_sig_cmp(file.data(), 0, 8) != 0) {
    read_fail(path, what, "not a PNG file (bad signature)");
  }
  DecodeState state;
  state.reader = {file.data(), file.size(), 0};
  if (!decode_png(target, state)) read_fail(path, what, state.session.message);
  return std::move(state.out);
}

}  // namespace

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  check_writable_size(path, image.width(), image.height(), "write_png");
  EncodeState state;
  const bool ok =
      encode_png(image.pixels().data(), image.width(), image.height(),
                 static_cast<std::size_t>(image.width()) * 3, PNG_COLOR_TYPE_RGB, 8, false, state);
  write_encoded(path, ok, state, "write_png");
}

void write_png_gray16(const std::filesystem::path& path, const Gray16Image& image) {
  check_writable_size(path, image.width, image.height, "write_png_gray16");
  const std::size_t n =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (image.data.size() != n) {
    throw std::invalid_argument("write_png_gray16: cannot write '" + path.string() +
                                "': " + std::to_string(image.data.size()) + " samples for " +
                                std::to_string(image.width) + " x " + std::to_string(image.height));
  }
  EncodeState state;
  const bool ok = encode_png(reinterpret_cast<const std::uint8_t*>(image.data.data()), image.width,
                             image.height, static_cast<std::size_t>(image.width) * 2,
                             PNG_COLOR_TYPE_GRAY, 16, true, state);
  write_encoded(path, ok, state, "write_png_gray16");
}

RgbImage read_png_rgb(const std::filesystem::path& path) {
  Decoded d = read_png_file(path, Target::kRgb8, "read_png_rgb");
  RgbImage image(d.width, d.height);
  std::memcpy(image.data(), d.bytes.data(), image.pixels().size());
  return image;
}

Gray16Image read_png_gray16(const std::filesystem::path& path) {
  Decoded d = read_png_file(path, Target::kGray, "read_png_gray16");
  Gray16Image image;
  image.width = d.width;
  image.height = d.height;
  image.bit_depth = d.bit_depth;
  const std::size_t n = static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height);
  image.data.resize(n);
  if (d.bit_depth == 16) {
    std::memcpy(image.data.data(), d.bytes.data(), n * 2);  // already swapped to little-endian
  } else {
    std::copy_n(d.bytes.data(), n, image.data.begin());  // 1-8 bit samples, one byte each
  }
  return image;
}

}  // namespace burrow::io
