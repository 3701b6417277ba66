#include "burrow/io/png_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "burrow/io/npy.h"
#include "temp_dir.h"

namespace burrow::io {
namespace {

using testing::read_bytes;
using testing::TempDir;
using testing::write_bytes;

RgbImage random_image(int w, int h, std::uint32_t seed) {
  RgbImage img(w, h);
  std::mt19937 rng(seed);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      img.put(x, y,
              Rgb{static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
                  static_cast<std::uint8_t>(rng())});
    }
  }
  return img;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// CRC-32 as PNG chunks use it (bitwise, for hand-made test files).
std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

std::string be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

std::string chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// ---------------------------------------------------------------------------------------------
// Drawing

TEST(RgbImage, SetAtBlendAndClipping) {
  RgbImage img(4, 3, Rgb{10, 20, 30});
  EXPECT_EQ(img.width(), 4);
  EXPECT_EQ(img.height(), 3);
  EXPECT_EQ(img.pixels().size(), 36u);
  EXPECT_EQ(img.at(3, 2), (Rgb{10, 20, 30}));
  img.set(1, 2, Rgb{1, 2, 3});
  EXPECT_EQ(img.at(1, 2), (Rgb{1, 2, 3}));
  EXPECT_EQ(img.pixels()[(2 * 4 + 1) * 3 + 2], 3);  // row-major, 3 bytes a pixel
  const RgbImage before = img;
  img.set(-1, 0, Rgb{});
  img.set(4, 0, Rgb{});
  img.set(0, 3, Rgb{});
  img.blend(9, 9, Rgb{}, 1.0);
  EXPECT_EQ(img, before);  // outside: nothing happens
  EXPECT_THROW(img.at(4, 0), std::out_of_range);

  img.blend(0, 0, Rgb{110, 0, 31}, 0.5);
  EXPECT_EQ(img.at(0, 0), (Rgb{60, 10, 31}));  // 30.5 rounds away from zero
  img.blend(0, 0, Rgb{200, 200, 200}, 0.0);
  EXPECT_EQ(img.at(0, 0), (Rgb{60, 10, 31}));
  img.blend(0, 0, Rgb{200, 201, 202}, 7.0);  // clamped to 1
  EXPECT_EQ(img.at(0, 0), (Rgb{200, 201, 202}));
  EXPECT_THROW(RgbImage(-1, 2), std::invalid_argument);
}

// Properties any correct line raster has, checked against the ideal segment.
void expect_good_line(int x0, int y0, int x1, int y1) {
  RgbImage img(64, 64);
  img.draw_line(x0, y0, x1, y1, Rgb{255, 255, 255});
  const int dx = x1 - x0, dy = y1 - y0;
  const int steps = std::max(std::abs(dx), std::abs(dy));
  int count = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      if (img.at(x, y).r == 0) continue;
      ++count;
      // Within half a pixel of the ideal segment along the minor axis.
      if (steps > 0) {
        if (std::abs(dx) >= std::abs(dy)) {
          const double t = static_cast<double>(x - x0) / dx;
          EXPECT_GE(t, 0.0);
          EXPECT_LE(t, 1.0);
          EXPECT_LE(std::abs(y0 + t * dy - y), 0.5 + 1e-9) << x << "," << y;
        } else {
          const double t = static_cast<double>(y - y0) / dy;
          EXPECT_GE(t, 0.0);
          EXPECT_LE(t, 1.0);
          EXPECT_LE(std::abs(x0 + t * dx - x), 0.5 + 1e-9) << x << "," << y;
        }
      }
    }
  }
  EXPECT_EQ(count, steps + 1) << x0 << "," << y0 << " -> " << x1 << "," << y1;
  EXPECT_EQ(img.at(x0, y0).r, 255);
  EXPECT_EQ(img.at(x1, y1).r, 255);
}

TEST(RgbImage, LinesAreThinConnectedAndCloseToTheSegment) {
  expect_good_line(5, 5, 5, 5);
  expect_good_line(0, 0, 63, 63);
  expect_good_line(63, 0, 0, 63);
  expect_good_line(10, 20, 50, 20);
  expect_good_line(40, 60, 40, 2);
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> u(0, 63);
  for (int k = 0; k < 200; ++k) expect_good_line(u(rng), u(rng), u(rng), u(rng));
}

TEST(RgbImage, ClippedLinesEqualTheCropOfTheFullLine) {
  // A line drawn on a small image must equal the same line drawn on a canvas large enough to
  // hold it, cropped: clipping must not move any pixel.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> u(-300, 300);
  const int ox = 500, oy = 500;  // where the small image sits in the canvas
  for (int k = 0; k < 100; ++k) {
    const int x0 = u(rng), y0 = u(rng), x1 = u(rng), y1 = u(rng);
    RgbImage small(23, 17);
    small.draw_line(x0, y0, x1, y1, Rgb{9, 9, 9});
    RgbImage big(1000, 1000);
    big.draw_line(x0 + ox, y0 + oy, x1 + ox, y1 + oy, Rgb{9, 9, 9});
    for (int y = 0; y < 17; ++y) {
      for (int x = 0; x < 23; ++x) {
        ASSERT_EQ(small.at(x, y), big.at(x + ox, y + oy)) << k << ": " << x << "," << y;
      }
    }
  }
  // End points two billion pixels away: only the visible part is walked.
  RgbImage img(8, 8);
  img.draw_line(-2000000000, 3, 2000000000, 3, Rgb{1, 1, 1});
  for (int x = 0; x < 8; ++x) EXPECT_EQ(img.at(x, 3), (Rgb{1, 1, 1}));
  img.draw_line(2147483647, -2147483647 - 1, -2147483647 - 1, 2147483647, Rgb{2, 2, 2});
  EXPECT_EQ(img.at(0, 7).r + img.at(7, 0).r, 0);  // the diagonal misses the tiny image corner
}

TEST(RgbImage, FilledCircleMatchesTheDistancePredicate) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> c(-5.0, 35.0), r(0.0, 12.0);
  for (int k = 0; k < 100; ++k) {
    const double cx = k < 5 ? 15.0 : c(rng), cy = k < 5 ? 10.0 : c(rng);
    const double radius = k < 5 ? k : r(rng);
    RgbImage img(31, 23);
    img.fill_circle(cx, cy, radius, Rgb{7, 7, 7});
    for (int y = 0; y < 23; ++y) {
      for (int x = 0; x < 31; ++x) {
        const bool inside = (x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius * radius;
        ASSERT_EQ(img.at(x, y).r == 7, inside)
            << cx << "," << cy << " r " << radius << " at " << x << "," << y;
      }
    }
  }
  RgbImage img(5, 5);
  img.fill_circle(2, 2, -1, Rgb{1, 1, 1});
  img.fill_circle(std::nan(""), 2, 3, Rgb{1, 1, 1});
  EXPECT_EQ(img, RgbImage(5, 5));
}

// ---------------------------------------------------------------------------------------------
// PNG files

TEST(Png, RgbRoundTrip) {
  TempDir dir;
  for (auto [w, h] : {std::pair{1, 1}, std::pair{17, 5}, std::pair{3, 40}, std::pair{128, 96}}) {
    const RgbImage img = random_image(w, h, static_cast<std::uint32_t>(w * 1000 + h));
    const auto path = dir / ("rgb_" + std::to_string(w) + "x" + std::to_string(h) + ".png");
    write_png(path, img);
    const std::string bytes = read_bytes(path);
    ASSERT_GE(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(read_png_rgb(path), img);
  }
  EXPECT_EQ(dir.entries().size(), 4u);  // no temporary files left
}

TEST(Png, Gray16RoundTripKeepsEverySample) {
  TempDir dir;
  Gray16Image img;
  img.width = 300;
  img.height = 7;
  img.data.resize(300 * 7);
  for (std::size_t k = 0; k < img.data.size(); ++k) {
    img.data[k] = static_cast<std::uint16_t>(k * 31 + (k % 3 == 0 ? 0xff00u : 0u));
  }
  img.data[0] = 0;
  img.data[1] = 65535;
  img.data[2] = 0x0102;  // byte order matters
  write_png_gray16(dir / "g.png", img);
  const Gray16Image back = read_png_gray16(dir / "g.png");
  EXPECT_EQ(back, img);

  // An RGB picture is not a depth image.
  write_png(dir / "rgb.png", random_image(4, 4, 1));
  const std::string msg = error_of([&] { read_png_gray16(dir / "rgb.png"); });
  EXPECT_NE(msg.find((dir / "rgb.png").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("greyscale"), std::string::npos) << msg;
  // But a grey image reads as RGB, replicated.
  const RgbImage grey = read_png_rgb(dir / "g.png");
  EXPECT_EQ(grey.width(), 300);
  EXPECT_EQ(grey.at(1, 0), (Rgb{255, 255, 255}));
  EXPECT_EQ(grey.at(0, 0), (Rgb{0, 0, 0}));
}

TEST(Png, WriterErrorsNameTheFile) {
  TempDir dir;
  const auto bad = dir / "nope" / "x.png";
  std::string msg = error_of([&] { write_png(bad, random_image(2, 2, 3)); });
  EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
  msg = error_of([&] { write_png(dir / "empty.png", RgbImage(0, 5)); });
  EXPECT_NE(msg.find("empty.png"), std::string::npos) << msg;
  Gray16Image g;
  g.width = 2;
  g.height = 2;
  g.data.resize(3);
  EXPECT_THROW(write_png_gray16(dir / "g.png", g), std::invalid_argument);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Png, ReaderRejectsBrokenFilesWithMessagesNamingTheFile) {
  TempDir dir;
  write_png(dir / "good.png", random_image(64, 64, 4));
  const std::string good = read_bytes(dir / "good.png");

  // A crafted header claiming 100000 x 100000 pixels with a few bytes of data.
  std::string ihdr = be32(100000) + be32(100000) + std::string("\x08\x02\x00\x00\x00", 5);
  const std::string bomb = std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) +
                           chunk("IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8)) +
                           chunk("IEND", "");
  std::string bad_crc = good;
  bad_crc[good.size() / 2] = static_cast<char>(bad_crc[good.size() / 2] ^ 0x55);

  const struct {
    const char* name;
    std::string bytes;
    const char* expected;
  } cases[] = {
      {"empty.png", "", "signature"},
      {"text.png", "definitely not a picture", "signature"},
      {"half.png", good.substr(0, good.size() / 2), "truncated"},
      {"no_iend.png", good.substr(0, good.size() - 12), "truncated"},
      {"crc.png", bad_crc, ""},
      {"bomb.png", bomb, "100000 x 100000"},
  };
  for (const auto& c : cases) {
    const auto path = dir / c.name;
    write_bytes(path, c.bytes);
    for (int reader = 0; reader < 2; ++reader) {
      std::string msg;
      try {
        if (reader == 0) {
          read_png_rgb(path);
        } else {
          read_png_gray16(path);
        }
      } catch (const FormatError& e) {
        msg = e.what();
      }
      EXPECT_NE(msg.find(path.string()), std::string::npos) << c.name << ": " << msg;
      if (reader == 0) {
        EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
      }
    }
  }
  std::string msg = error_of([&] { read_png_rgb(dir / "missing.png"); });
  EXPECT_NE(msg.find("missing.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
}

}  // namespace
}  // namespace burrow::io
