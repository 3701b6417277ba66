#include "burrow/io/map3d_file.h"

#include <gtest/gtest.h>
#include <xxhash.h>

#include <bit>
#include <cstring>
#include <random>
#include <string>

#include "burrow/map3d/checksum.h"
#include "temp_dir.h"

namespace burrow::io::testing {
namespace {

// A map of scattered voxels, some bricks full, some with one voxel, on both sides of every axis's
// zero, each voxel updated a few times (hits and misses, so clamped values occur too), with a
// sensor model other than the default.
map3d::TiledOccupancyMap varied_map() {
  map3d::OccupancyParams params;
  params.resolution = 0.05;
  params.max_range = 12.5;
  params.hit = map3d::logodds(0.75);
  map3d::TiledOccupancyMap map(params);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> coord(-300, 300), count(1, 6);
  for (int v = 0; v < 3000; ++v) {
    const map3d::VoxelKey k{coord(rng), coord(rng), coord(rng) / 10};
    for (int u = count(rng); u > 0; --u) map.update(k, rng() % 3 == 0 ? params.miss : params.hit);
  }
  for (int x = 0; x < 8; ++x) {  // one full brick
    for (int y = 0; y < 8; ++y) {
      for (int z = 0; z < 8; ++z) map.update({x - 16, y + 8, z - 8}, params.miss);
    }
  }
  return map;
}

std::string load_error(const std::filesystem::path& p) {
  try {
    load_map3d(p);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(Map3dFile, RoundTripsEveryVoxelAndTheSensorModel) {
  TempDir dir;
  const map3d::TiledOccupancyMap map = varied_map();
  const std::uint64_t checksum = save_map3d(map, dir / "m.burrow3d");
  const map3d::TiledOccupancyMap back = load_map3d(dir / "m.burrow3d");
  EXPECT_EQ(back.known_voxels(), map.known_voxels());
  EXPECT_EQ(back.brick_count(), map.brick_count());
  EXPECT_EQ(map3d::content_checksum(back), map3d::content_checksum(map));
  EXPECT_EQ(back.params().resolution, 0.05);
  EXPECT_EQ(back.params().max_range, 12.5);
  EXPECT_EQ(back.params().hit, map.params().hit);
  EXPECT_EQ(back.params().miss, map.params().miss);
  EXPECT_EQ(back.params().clamp_min, map.params().clamp_min);
  EXPECT_EQ(back.params().clamp_max, map.params().clamp_max);
  // The same map gives the same bytes, whatever order it was built in.
  EXPECT_EQ(save_map3d(back, dir / "again.burrow3d"), checksum);
  EXPECT_EQ(read_bytes(dir / "again.burrow3d"), read_bytes(dir / "m.burrow3d"));
  // The documented size: 80 + 76 B + 4 N bytes.
  EXPECT_EQ(read_bytes(dir / "m.burrow3d").size(),
            80 + 76 * map.brick_count() + 4 * map.known_voxels());
  // An empty map too.
  save_map3d(map3d::TiledOccupancyMap{}, dir / "empty.burrow3d");
  EXPECT_EQ(load_map3d(dir / "empty.burrow3d").known_voxels(), 0u);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"again.burrow3d", "empty.burrow3d",
                                                     "m.burrow3d"}));  // no temporary left
}

TEST(Map3dFile, EveryTruncationAndSingleByteCorruptionIsRejected) {
  TempDir dir;
  map3d::TiledOccupancyMap small;
  small.update({1, 2, 3}, small.params().hit);
  small.update({-9, 2, 3}, small.params().miss);
  save_map3d(small, dir / "m.burrow3d");
  const std::string good = read_bytes(dir / "m.burrow3d");
  for (std::size_t n = 0; n < good.size(); ++n) {
    write_bytes(dir / "cut.burrow3d", good.substr(0, n));
    const std::string e = load_error(dir / "cut.burrow3d");
    ASSERT_NE(e.find("cut.burrow3d"), std::string::npos) << n << ": " << e;
  }
  std::mt19937 rng(5);
  for (std::size_t at = 0; at < good.size(); ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ (1 << (rng() % 8)));
    write_bytes(dir / "bad.burrow3d", bad);
    ASSERT_NE(load_error(dir / "bad.burrow3d"), "") << "flip at byte " << at << " went unnoticed";
  }
  EXPECT_NE(load_error(dir / "missing.burrow3d").find("cannot be opened"), std::string::npos);
}

// Files whose checksum holds but whose content no map has: each refused, saying why.
TEST(Map3dFile, HandMadeFilesThatNoMapGivesAreRefused) {
  TempDir dir;
  map3d::TiledOccupancyMap small;
  small.update({1, 2, 3}, small.params().hit);
  small.update({100, 2, 3}, small.params().miss);
  save_map3d(small, dir / "m.burrow3d");
  const std::string good = read_bytes(dir / "m.burrow3d");
  const auto with_checksum = [](std::string s) {
    const std::uint64_t c = XXH3_64bits(s.data(), s.size() - 8);
    std::memcpy(s.data() + s.size() - 8, &c, 8);
    return s;
  };
  const auto refused = [&](std::string bytes, const std::string& says) {
    write_bytes(dir / "hand.burrow3d", with_checksum(std::move(bytes)));
    const std::string e = load_error(dir / "hand.burrow3d");
    EXPECT_NE(e.find(says), std::string::npos) << "expected '" << says << "', got: " << e;
  };
  std::string s = good;
  s[0] = 'X';
  refused(s, "wrong magic");
  s = good;
  const std::uint32_t version = 2;
  std::memcpy(s.data() + 12, &version, 4);
  refused(s, "format version 2");
  s = good;
  const double zero = 0.0;
  std::memcpy(s.data() + 16, &zero, 8);
  refused(s, "resolution");
  s = good;
  const float above = 9.0f;  // clamp_min above clamp_max
  std::memcpy(s.data() + 40, &above, 4);
  refused(s, "clamping range");
  s = good;
  const float huge = 100.0f;  // the first voxel's log-odds
  std::memcpy(s.data() + 72 + 76, &huge, 4);
  refused(s, "outside the clamping range");
  s = good;  // the two bricks swapped in order: brick 0 becomes (12, 0, 0) as brick 1 is
  const std::int32_t far = 12;
  std::memcpy(s.data() + 72, &far, 4);
  refused(s, "out of order");
  s = good;
  const std::uint64_t none = 0;
  for (int w = 0; w < 8; ++w) std::memcpy(s.data() + 72 + 12 + 8 * w, &none, 8);
  refused(s, "holds no voxel");
}

}  // namespace
}  // namespace burrow::io::testing
