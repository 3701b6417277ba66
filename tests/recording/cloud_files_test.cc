// The PCD, PLY and x y z readers against hand-made files: what they accept (values checked
// exactly), and that everything else is refused with a message naming the file.
#include "burrow/recording/cloud_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "burrow/io/npy.h"
#include "bytes.h"

namespace burrow::recording {
namespace {

using testing::append;
using testing::append_le;
using testing::bytes_of;
using testing::error_of;
using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void expect_point(const Eigen::Vector3f& p, float x, float y, float z) {
  EXPECT_EQ(p.x(), x);
  EXPECT_EQ(p.y(), y);
  EXPECT_EQ(p.z(), z);
}

// ---------------------------------------------------------------------------------------- PCD

const char* kAsciiPcd =
    "# .PCD v0.7 - Point Cloud Data file format\n"
    "VERSION 0.7\n"
    "FIELDS x y z intensity\n"
    "SIZE 4 4 4 4\n"
    "TYPE F F F F\n"
    "COUNT 1 1 1 1\n"
    "WIDTH 3\n"
    "HEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\n"
    "POINTS 3\n"
    "DATA ascii\n"
    "1.5 -2 3.25 7\n"
    "nan nan nan 0\n"
    "0.125 1e-3 -4 9\n";

TEST(Pcd, AsciiValues) {
  const auto cloud = parse_pcd(bytes_of(kAsciiPcd), "a.pcd");
  ASSERT_EQ(cloud.size(), 3u);
  expect_point(cloud.points[0], 1.5f, -2.0f, 3.25f);
  EXPECT_TRUE(std::isnan(cloud.points[1].x()) && std::isnan(cloud.points[1].z()));
  expect_point(cloud.points[2], 0.125f, 1e-3f, -4.0f);
}

TEST(Pcd, AsciiFieldsInAnyOrderWithCounts) {
  // z first, a 3-value normal between, x last: the columns follow the fields' COUNTs.
  const std::string pcd =
      "VERSION .7\nFIELDS z normal y x\nSIZE 8 4 4 4\nTYPE F F F F\nCOUNT 1 3 1 1\n"
      "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
      "3 0.1 0.2 0.3 2 1\n"
      "\n"
      "-3 0 0 1 -2 -1\r\n";
  const auto cloud = parse_pcd(bytes_of(pcd), "b.pcd");
  ASSERT_EQ(cloud.size(), 2u);
  expect_point(cloud.points[0], 1, 2, 3);
  expect_point(cloud.points[1], -1, -2, -3);
}

// A binary PCD: rgb (U4) first, x (F4), a 2-count I2 field, y (F8), z (F4).
std::vector<std::uint8_t> binary_pcd(const std::vector<Eigen::Vector3f>& pts,
                                     std::size_t points_field) {
  std::vector<std::uint8_t> b;
  append(b,
         "VERSION 0.7\nFIELDS rgb x ring y z\nSIZE 4 4 2 8 4\nTYPE U F I F F\nCOUNT 1 1 2 1 1\n");
  append(b, "WIDTH " + std::to_string(points_field) + "\nHEIGHT 1\nPOINTS " +
                std::to_string(points_field) + "\nDATA binary\n");
  for (const auto& p : pts) {
    append_le<std::uint32_t>(b, 0xff00ffu);
    append_le<float>(b, p.x());
    append_le<std::int16_t>(b, -7);
    append_le<std::int16_t>(b, 9);
    append_le<double>(b, static_cast<double>(p.y()));
    append_le<float>(b, p.z());
  }
  return b;
}

TEST(Pcd, BinaryValues) {
  const std::vector<Eigen::Vector3f> pts{{1, 2, 3}, {-0.5f, 1e6f, kNaN}, {0, 0, 0}};
  const auto cloud = parse_pcd(binary_pcd(pts, pts.size()), "c.pcd");
  ASSERT_EQ(cloud.size(), 3u);
  expect_point(cloud.points[0], 1, 2, 3);
  EXPECT_EQ(cloud.points[1].x(), -0.5f);
  EXPECT_EQ(cloud.points[1].y(), 1e6f);
  EXPECT_TRUE(std::isnan(cloud.points[1].z()));
  expect_point(cloud.points[2], 0, 0, 0);
}

TEST(Pcd, BinaryTruncatedOrWithTrailingBytes) {
  const std::vector<Eigen::Vector3f> pts{{1, 2, 3}, {4, 5, 6}};
  auto b = binary_pcd(pts, pts.size());
  auto shorter = b;
  shorter.pop_back();
  EXPECT_THAT(error_of([&] { parse_pcd(shorter, "t.pcd"); }),
              ::testing::AllOf(HasSubstr("t.pcd"), HasSubstr("truncated")));
  b.push_back(0);
  EXPECT_THAT(error_of([&] { parse_pcd(b, "t.pcd"); }), HasSubstr("1 bytes after the last"));
}

TEST(Pcd, HugePointCountIsRefusedBeforeAllocating) {
  // 2^60 points of 26 bytes claimed with two points of data (and a product that wraps 64 bits).
  const std::vector<Eigen::Vector3f> pts{{1, 2, 3}, {4, 5, 6}};
  for (const char* n : {"1152921504606846976", "1000000000000"}) {
    const auto b = binary_pcd(pts, std::stoull(n));
    EXPECT_THAT(error_of([&] { parse_pcd(b, "h.pcd"); }), HasSubstr("truncated")) << n;
  }
  std::string ascii = kAsciiPcd;
  ascii.replace(ascii.find("POINTS 3"), 8, "POINTS 99999999999");
  ascii.replace(ascii.find("WIDTH 3"), 7, "WIDTH 99999999999");
  EXPECT_THAT(error_of([&] { parse_pcd(bytes_of(ascii), "h.pcd"); }), HasSubstr("truncated"));
}

TEST(Pcd, AsciiPointCountMustMatch) {
  std::string fewer = kAsciiPcd;
  fewer.replace(fewer.find("WIDTH 3"), 7, "WIDTH 4");
  fewer.replace(fewer.find("POINTS 3"), 8, "POINTS 4");
  EXPECT_THAT(error_of([&] { parse_pcd(bytes_of(fewer), "f.pcd"); }),
              HasSubstr("3 points of the 4"));
  std::string more = std::string(kAsciiPcd) + "1 1 1 1\n";
  EXPECT_THAT(error_of([&] { parse_pcd(bytes_of(more), "m.pcd"); }),
              HasSubstr("line 15: more points than POINTS 3"));
  std::string columns = kAsciiPcd;
  columns.replace(columns.find("0.125 1e-3 -4 9"), 15, "0.125 1e-3 -4");
  EXPECT_THAT(error_of([&] { parse_pcd(bytes_of(columns), "c.pcd"); }),
              HasSubstr("line 14: 3 values, the header's fields need 4"));
  std::string word = kAsciiPcd;
  word.replace(word.find("1.5 -2"), 6, "1.5 -2x");
  EXPECT_THAT(error_of([&] { parse_pcd(bytes_of(word), "w.pcd"); }),
              HasSubstr("line 12: y value '-2x' is not a number"));
}

TEST(Pcd, BadHeaders) {
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases{
      {"DATA ascii", "DATA binary_compressed", "truncated: compressed data of 540356145 bytes"},
      {"DATA ascii", "DATA zipped", "DATA 'zipped' is not ascii or binary"},
      {"DATA ascii\n1.5 -2 3.25 7\nnan nan nan 0\n0.125 1e-3 -4 9\n", "", "without a DATA line"},
      {"FIELDS x y z intensity", "FIELDS x y w intensity", "no field 'z'"},
      {"FIELDS x y z intensity", "FIELDS x y z x", "field 'x' appears twice"},
      {"TYPE F F F F", "TYPE U F F F", "field 'x' must be TYPE F"},
      {"TYPE F F F F", "TYPE F F F Q", "type 'Q' is not F, I or U"},
      {"SIZE 4 4 4 4", "SIZE 4 4 2 4", "TYPE F with SIZE 2"},
      {"SIZE 4 4 4 4", "SIZE 4 4 4 3", "size 3 is not 1, 2, 4 or 8"},
      {"SIZE 4 4 4 4", "SIZE 4 4 4", "FIELDS has 4 entries but SIZE has 3"},
      {"COUNT 1 1 1 1", "COUNT 2 1 1 1", "field 'x' must be TYPE F (float) with COUNT 1"},
      {"COUNT 1 1 1 1", "COUNT 1 1 1 0", "count 0 is not in"},
      {"WIDTH 3", "WIDTH 2", "WIDTH x HEIGHT = 2 but POINTS = 3"},
      {"WIDTH 3", "WIDTH -3", "is not a non-negative integer"},
      {"VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 1 0 0 1 0 0 0", "only the identity viewpoint"},
      {"VERSION 0.7", "COLOUR 0.7", "unknown header keyword"},
      {"HEIGHT 1", "HEIGHT 1\nWIDTH 3", "(WIDTH): appears twice"},
  };
  for (const auto& c : cases) {
    std::string text = kAsciiPcd;
    text.replace(text.find(c.from), c.from.size(), c.to);
    const std::string message = error_of([&] { parse_pcd(bytes_of(text), "bad.pcd"); });
    EXPECT_THAT(message, HasSubstr("bad.pcd: ")) << c.to;
    EXPECT_THAT(message, HasSubstr(c.message)) << c.to;
  }
  EXPECT_THAT(error_of([&] { parse_pcd({}, "empty.pcd"); }), HasSubstr("empty.pcd: not a PCD"));
}

// binary_compressed, made by hand from liblzf's format: x y z float32, three points, data field
// by field (x0 x1 x2 y0 y1 y2 z0 z1 z2). The x block is a literal run, the y block (equal to x)
// a back reference of 12 bytes 12 back, the z block (all zero) one literal zero byte and an
// overlapping back reference of 11 bytes 1 back.
std::vector<std::uint8_t> compressed_pcd() {
  std::vector<std::uint8_t> lzf;
  lzf.push_back(11);  // literal run of 12
  for (float v : {1.5f, -2.0f, 4.0f}) append_le<float>(lzf, v);
  for (std::uint8_t b : {std::uint8_t{0xe0}, std::uint8_t{12 - 2 - 7}, std::uint8_t{12 - 1}}) {
    lzf.push_back(b);
  }
  lzf.push_back(0);  // literal run of 1
  lzf.push_back(0);
  for (std::uint8_t b : {std::uint8_t{0xe0}, std::uint8_t{11 - 2 - 7}, std::uint8_t{0}}) {
    lzf.push_back(b);
  }
  std::vector<std::uint8_t> b;
  append(b,
         "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n"
         "DATA binary_compressed\n");
  append_le<std::uint32_t>(b, static_cast<std::uint32_t>(lzf.size()));
  append_le<std::uint32_t>(b, 36);
  b.insert(b.end(), lzf.begin(), lzf.end());
  return b;
}

TEST(Pcd, BinaryCompressedValues) {
  const auto cloud = parse_pcd(compressed_pcd(), "z.pcd");
  ASSERT_EQ(cloud.size(), 3u);
  expect_point(cloud.points[0], 1.5f, 1.5f, 0);
  expect_point(cloud.points[1], -2, -2, 0);
  expect_point(cloud.points[2], 4, 4, 0);
}

TEST(Pcd, BinaryCompressedRefusesBadSizesAndStreams) {
  const auto good = compressed_pcd();
  constexpr std::size_t kLzfBytes = 21;                   // 1 + 12 + 3, 1 + 1 + 3
  const std::size_t sizes = good.size() - kLzfBytes - 8;  // where the two sizes are
  auto change = [&](std::size_t at, std::uint32_t v) {
    auto b = good;
    for (int k = 0; k < 4; ++k)
      b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
    return b;
  };
  EXPECT_THAT(error_of([&] { parse_pcd(change(sizes + 4, 35), "z.pcd"); }),
              HasSubstr("decompressed size 35 is not POINTS 3 x 12 bytes"));
  EXPECT_THAT(error_of([&] { parse_pcd(change(sizes, 22), "z.pcd"); }),
              HasSubstr("truncated: compressed data of 22 bytes"));
  EXPECT_THAT(error_of([&] { parse_pcd(change(sizes, 20), "z.pcd"); }),
              HasSubstr("1 bytes after the compressed data"));
  auto corrupt = good;
  corrupt[sizes + 8 + 15] = 40;  // the first back reference now points before the start
  EXPECT_THAT(error_of([&] { parse_pcd(corrupt, "z.pcd"); }), HasSubstr("LZF data is corrupt"));
  // 4 GB of points claimed from 21 compressed bytes: refused before allocating.
  std::string header(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(sizes));
  auto huge = bytes_of(header.replace(header.find("WIDTH 3"), 7, "WIDTH 357913941")
                           .replace(header.find("POINTS 3"), 8, "POINTS 357913941"));
  append_le<std::uint32_t>(huge, kLzfBytes);
  append_le<std::uint32_t>(huge, 357913941u * 12u);
  huge.insert(huge.end(), good.end() - kLzfBytes, good.end());
  EXPECT_THAT(error_of([&] { parse_pcd(huge, "z.pcd"); }), HasSubstr("cannot hold"));
}

// Every prefix and every single-byte change of a valid file either parses or throws
// FormatError: never a crash, never another exception (the sanitizer build checks the rest).
template <class Parse>
void expect_robust(const std::vector<std::uint8_t>& file, Parse parse) {
  for (std::size_t n = 0; n <= file.size(); ++n) {
    const std::vector<std::uint8_t> prefix(file.begin(),
                                           file.begin() + static_cast<std::ptrdiff_t>(n));
    try {
      parse(prefix);
    } catch (const io::FormatError&) {
    }
  }
  for (std::size_t k = 0; k < file.size(); ++k) {
    for (std::uint8_t v : {std::uint8_t{0}, std::uint8_t{'9'}, std::uint8_t{0xff},
                           std::uint8_t{'\n'}, std::uint8_t{' '}}) {
      auto changed = file;
      changed[k] = v;
      try {
        parse(changed);
      } catch (const io::FormatError&) {
      }
    }
  }
}

TEST(Pcd, EveryPrefixAndByteChangeParsesOrThrowsFormatError) {
  expect_robust(bytes_of(kAsciiPcd), [](const auto& b) { parse_pcd(b, "r.pcd"); });
  expect_robust(binary_pcd({{1, 2, 3}, {4, 5, 6}}, 2),
                [](const auto& b) { parse_pcd(b, "r.pcd"); });
  expect_robust(compressed_pcd(), [](const auto& b) { parse_pcd(b, "r.pcd"); });
}

// ---------------------------------------------------------------------------------------- PLY

// Binary little-endian: an element before the vertices with a list, vertices with extra
// properties (x float, red uchar, y double, z float), faces after.
std::vector<std::uint8_t> binary_ply(const std::vector<Eigen::Vector3f>& pts,
                                     std::uint64_t vertex_count) {
  std::vector<std::uint8_t> b;
  append(b,
         "ply\nformat binary_little_endian 1.0\ncomment made by hand\n"
         "element camera 2\nproperty list uchar int ids\nproperty short k\n"
         "element vertex " +
             std::to_string(vertex_count) +
             "\nproperty float x\nproperty uchar red\nproperty double y\nproperty float z\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n");
  // camera 0: 2 ids; camera 1: none.
  append_le<std::uint8_t>(b, 2);
  append_le<std::int32_t>(b, 10);
  append_le<std::int32_t>(b, 11);
  append_le<std::int16_t>(b, 5);
  append_le<std::uint8_t>(b, 0);
  append_le<std::int16_t>(b, 6);
  for (const auto& p : pts) {
    append_le<float>(b, p.x());
    append_le<std::uint8_t>(b, 200);
    append_le<double>(b, static_cast<double>(p.y()));
    append_le<float>(b, p.z());
  }
  append_le<std::uint8_t>(b, 3);
  for (int k = 0; k < 3; ++k) append_le<std::int32_t>(b, k);
  return b;
}

TEST(Ply, BinaryLittleEndianValues) {
  const auto cloud = parse_ply(binary_ply({{1, 2, 3}, {-1, kNaN, 0.5f}}, 2), "a.ply");
  ASSERT_EQ(cloud.size(), 2u);
  expect_point(cloud.points[0], 1, 2, 3);
  EXPECT_EQ(cloud.points[1].x(), -1.0f);
  EXPECT_TRUE(std::isnan(cloud.points[1].y()));
  EXPECT_EQ(cloud.points[1].z(), 0.5f);
}

TEST(Ply, AsciiValues) {
  const std::string ply =
      "ply\r\nformat ascii 1.0\r\nelement note 1\r\nproperty list uchar float v\r\n"
      "element vertex 2\r\nproperty float32 z\r\nproperty float64 x\r\nproperty uint8 "
      "alpha\r\nproperty float y\r\nend_header\r\n"
      "3 1 2 3\r\n"
      "3 1 255 2\r\n"
      "-6 -4 0 -5\r\n";
  const auto cloud = parse_ply(bytes_of(ply), "b.ply");
  ASSERT_EQ(cloud.size(), 2u);
  expect_point(cloud.points[0], 1, 2, 3);
  expect_point(cloud.points[1], -4, -5, -6);
}

TEST(Ply, RefusesWhatItDoesNotSupport) {
  const std::string good =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n";
  ASSERT_EQ(parse_ply(bytes_of(good), "g.ply").size(), 1u);
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases{
      {"format ascii 1.0", "format binary_big_endian 1.0", "binary_big_endian is not supported"},
      {"format ascii 1.0", "format ascii 2.0", "version '2.0' is not 1.0"},
      {"format ascii 1.0\n", "", "no 'format' line"},
      {"property float y", "property float w", "no property 'y'"},
      {"property float x", "property int x", "'x' must be float or double"},
      {"property float x", "property list uchar float x", "is a list (not supported)"},
      {"property float x", "property half x", "unknown property type 'half'"},
      {"element vertex 1", "element point 1", "no 'vertex' element"},
      {"element vertex 1", "element vertex many",
       "element count 'many' is not a non-negative integer"},
      {"end_header\n1 2 3\n", "", "without 'end_header'"},
      {"1 2 3", "1 2", "2 values, the vertex element has 3"},
      {"1 2 3", "1 2 zz", "'zz' is not a number"},
      {"ply\n", "PLY\n", "not a PLY file"},
      {"element vertex 1", "element vertex 5", "truncated"},
  };
  for (const auto& c : cases) {
    std::string text = good;
    text.replace(text.find(c.from), c.from.size(), c.to);
    const std::string message = error_of([&] { parse_ply(bytes_of(text), "bad.ply"); });
    EXPECT_THAT(message, HasSubstr("bad.ply: ")) << c.to;
    EXPECT_THAT(message, HasSubstr(c.message)) << c.to;
  }
}

TEST(Ply, BinaryCountsBeyondTheFileAreRefused) {
  EXPECT_THAT(error_of([] {
                parse_ply(binary_ply({{1, 2, 3}}, 1ull << 62), "h.ply");
              }),
              HasSubstr("truncated: 4611686018427387904 vertices"));
  auto b = binary_ply({{1, 2, 3}}, 1);
  // The first camera's list claims 255 ids (1 KiB) in a file of a hundred bytes.
  const std::string header(b.begin(), b.end());
  const std::size_t data = header.find("end_header\n") + 11;
  b[data] = 255;
  EXPECT_THAT(error_of([&] { parse_ply(b, "l.ply"); }), HasSubstr("truncated in element 'camera'"));
}

TEST(Ply, EveryPrefixAndByteChangeParsesOrThrowsFormatError) {
  expect_robust(binary_ply({{1, 2, 3}, {4, 5, 6}}, 2),
                [](const auto& b) { parse_ply(b, "r.ply"); });
}

// ---------------------------------------------------------------------------------------- XYZ

TEST(Xyz, LinesCommentsAndBlanks) {
  const auto cloud =
      parse_xyz(bytes_of("# scan\n1 2 3\n\n  -4.5\t5e-1 nan  \r\n#end\n7 8 9"), "s.xyz");
  ASSERT_EQ(cloud.size(), 3u);
  expect_point(cloud.points[0], 1, 2, 3);
  EXPECT_EQ(cloud.points[1].x(), -4.5f);
  EXPECT_EQ(cloud.points[1].y(), 0.5f);
  EXPECT_TRUE(std::isnan(cloud.points[1].z()));
  expect_point(cloud.points[2], 7, 8, 9);
  EXPECT_TRUE(parse_xyz({}, "e.xyz").empty());
}

TEST(Xyz, RefusesOtherLinesWithTheirNumber) {
  EXPECT_THAT(error_of([] { parse_xyz(bytes_of("1 2 3\n1 2\n"), "s.xyz"); }),
              HasSubstr("s.xyz: line 2: 2 values, expected 3"));
  EXPECT_THAT(error_of([] { parse_xyz(bytes_of("1 2 3 4\n"), "s.xyz"); }),
              HasSubstr("line 1: 4 values"));
  EXPECT_THAT(error_of([] { parse_xyz(bytes_of("\n\n1 2 x3\n"), "s.xyz"); }),
              HasSubstr("line 3: 'x3' is not a number"));
  EXPECT_THAT(error_of([] { parse_xyz(bytes_of("1 2 1e99\n"), "s.xyz"); }),
              HasSubstr("'1e99' is not a number"));  // beyond float
}

TEST(CloudFile, ByExtension) {
  testing::ScratchDir dir;
  testing::write_file(dir / "a.PCD", std::string(kAsciiPcd));
  testing::write_file(dir / "b.ply", binary_ply({{1, 2, 3}}, 1));
  testing::write_file(dir / "c.txt", std::string("1 2 3\n"));
  testing::write_file(dir / "d.las", std::string("1 2 3\n"));
  EXPECT_EQ(read_cloud_file(dir / "a.PCD").size(), 3u);
  EXPECT_EQ(read_cloud_file(dir / "b.ply").size(), 1u);
  EXPECT_EQ(read_cloud_file(dir / "c.txt").size(), 1u);
  EXPECT_THAT(error_of([&] { read_cloud_file(dir / "d.las"); }),
              HasSubstr("unknown cloud file extension"));
  EXPECT_THAT(error_of([&] { read_cloud_file(dir / "none.pcd"); }), HasSubstr("cannot open"));
  // A PLY file named .pcd is read as PCD and refused as such.
  testing::write_file(dir / "e.pcd", binary_ply({{1, 2, 3}}, 1));
  EXPECT_THAT(error_of([&] { read_cloud_file(dir / "e.pcd"); }), HasSubstr("e.pcd: "));
}

// The real laser scan shipped with Debian's OctoMap examples: 88 206 lines of "x y z".
TEST(Xyz, OctomapScan) {
  const char* archive = "/usr/share/doc/liboctomap-dev/examples/data/scan.dat.bz2";
  if (!std::filesystem::exists(archive)) GTEST_SKIP() << archive << " absent (liboctomap-dev)";
  testing::ScratchDir dir;
  const auto scan = dir / "scan.dat";
  ASSERT_EQ(std::system(("bzip2 -dc " + std::string(archive) + " > " + scan.string()).c_str()), 0);
  const auto cloud = read_cloud_file(scan);
  // Reference: the same file through iostreams.
  std::ifstream in(scan);
  std::vector<Eigen::Vector3f> expected;
  for (float x, y, z; in >> x >> y >> z;) expected.emplace_back(x, y, z);
  ASSERT_EQ(expected.size(), 88206u);
  ASSERT_EQ(cloud.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    ASSERT_EQ(cloud.points[k], expected[k]) << k;
  }
}

}  // namespace
}  // namespace burrow::recording
