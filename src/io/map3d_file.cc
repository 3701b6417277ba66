#include "burrow/io/map3d_file.h"

#include <xxhash.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "burrow/io/atomic_file.h"
#include "burrow/io/map_file.h"  // the byte order helpers

namespace burrow::io {
namespace {

using map_file_detail::load_u32;
using map_file_detail::load_u64;
using map_file_detail::store_u32;
using map_file_detail::store_u64;

constexpr char kMagic[8] = {'\x89', 'B', 'U', 'R', 'R', '3', 'D', '\n'};
constexpr std::uint32_t kEndianMarker = 0x01020304u;
constexpr std::size_t kHeaderBytes = 72;
constexpr std::size_t kBrickHeaderBytes = 12 + 64;
constexpr std::size_t kChecksumBytes = 8;
constexpr int kMaskWords = map3d::kBrickVoxels / 64;

void store_f32(std::byte* p, float v) {
  store_u32(p, std::bit_cast<std::uint32_t>(v));
}
float load_f32(const std::byte* p) {
  return std::bit_cast<float>(load_u32(p));
}
void store_i32(std::byte* p, std::int32_t v) {
  store_u32(p, static_cast<std::uint32_t>(v));
}
std::int32_t load_i32(const std::byte* p) {
  return static_cast<std::int32_t>(load_u32(p));
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) {
  throw FormatError("load_map3d: '" + path.string() + "': " + why);
}

}  // namespace

std::uint64_t save_map3d(const map3d::TiledOccupancyMap& map, const std::filesystem::path& path) {
  // The bricks in VoxelKey order (the tree holds them in hash order).
  std::vector<std::pair<map3d::VoxelKey, const map3d::TiledOccupancyMap::Brick*>> bricks;
  bricks.reserve(map.brick_count());
  map.for_each_brick([&](const map3d::VoxelKey& b, const map3d::TiledOccupancyMap::Brick& brick) {
    bricks.emplace_back(b, &brick);
  });
  std::sort(bricks.begin(), bricks.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t known = map.known_voxels();
  const std::size_t size =
      kHeaderBytes + kBrickHeaderBytes * bricks.size() + 4 * known + kChecksumBytes;
  std::vector<std::byte> buffer(size);
  std::byte* p = buffer.data();
  std::memcpy(p, kMagic, 8);
  store_u32(p + 8, kEndianMarker);
  store_u32(p + 12, kMap3dFileVersion);
  const map3d::OccupancyParams& params = map.params();
  store_u64(p + 16, std::bit_cast<std::uint64_t>(params.resolution));
  store_u64(p + 24, std::bit_cast<std::uint64_t>(params.max_range));
  store_f32(p + 32, params.hit);
  store_f32(p + 36, params.miss);
  store_f32(p + 40, params.clamp_min);
  store_f32(p + 44, params.clamp_max);
  store_f32(p + 48, params.occupied_threshold);
  store_u32(p + 52, static_cast<std::uint32_t>(map3d::kBrickSide));
  store_u64(p + 56, known);
  store_u64(p + 64, bricks.size());
  p += kHeaderBytes;
  for (const auto& [key, brick] : bricks) {
    store_i32(p, key.x);
    store_i32(p + 4, key.y);
    store_i32(p + 8, key.z);
    std::byte* values = p + kBrickHeaderBytes;
    for (int w = 0; w < kMaskWords; ++w) {
      std::uint64_t known_bits = 0;
      for (int b = 0; b < 64; ++b) {
        const float v = brick->log_odds[static_cast<std::size_t>(w * 64 + b)];
        if (v != v) continue;  // NaN: unknown
        known_bits |= std::uint64_t{1} << b;
        store_f32(values, v);
        values += 4;
      }
      store_u64(p + 12 + 8 * w, known_bits);
    }
    p = values;
  }
  const std::uint64_t checksum = XXH3_64bits(buffer.data(), size - kChecksumBytes);
  store_u64(p, checksum);
  write_file_atomically(path, buffer.data(), buffer.size(), "save_map3d");
  return checksum;
}

map3d::TiledOccupancyMap load_map3d(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) fail(path, "cannot be read");
  const auto size = static_cast<std::size_t>(end);
  if (size < kHeaderBytes + kChecksumBytes) {
    fail(path, "only " + std::to_string(size) + " bytes, fewer than the " +
                   std::to_string(kHeaderBytes + kChecksumBytes) + "-byte header and checksum");
  }
  std::vector<std::byte> buffer(size);
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(buffer.data()), static_cast<std::streamsize>(size))) {
    fail(path, "cannot be read");
  }
  const std::byte* p = buffer.data();
  if (std::memcmp(p, kMagic, 8) != 0) fail(path, "not a burrow 3D map file (wrong magic)");
  const std::uint32_t marker = load_u32(p + 8);
  if (marker != kEndianMarker) {
    fail(path, marker == 0x04030201u ? "written big-endian, which this reader does not read"
                                     : "bad byte order marker");
  }
  const std::uint32_t version = load_u32(p + 12);
  if (version != kMap3dFileVersion) {
    fail(path, "format version " + std::to_string(version) + " (this reader reads version " +
                   std::to_string(kMap3dFileVersion) + ")");
  }
  map3d::OccupancyParams params;
  params.resolution = std::bit_cast<double>(load_u64(p + 16));
  params.max_range = std::bit_cast<double>(load_u64(p + 24));
  params.hit = load_f32(p + 32);
  params.miss = load_f32(p + 36);
  params.clamp_min = load_f32(p + 40);
  params.clamp_max = load_f32(p + 44);
  params.occupied_threshold = load_f32(p + 48);
  if (!(std::isfinite(params.resolution) && params.resolution > 0.0)) {
    fail(path, "resolution is not a positive number");
  }
  if (std::isnan(params.max_range) ||
      !(std::isfinite(params.hit) && std::isfinite(params.miss) &&
        std::isfinite(params.clamp_min) && std::isfinite(params.clamp_max) &&
        std::isfinite(params.occupied_threshold) && params.clamp_min <= params.clamp_max)) {
    fail(path, "the sensor model is not finite, or its clamping range is empty");
  }
  if (load_u32(p + 52) != static_cast<std::uint32_t>(map3d::kBrickSide)) {
    fail(path, "brick side " + std::to_string(load_u32(p + 52)) + " (this reader reads " +
                   std::to_string(map3d::kBrickSide) + ")");
  }
  const std::uint64_t known = load_u64(p + 56);
  const std::uint64_t bricks = load_u64(p + 64);
  // The counts must give the file's size exactly (each at most the size, so no overflow).
  if (known > size || bricks > size ||
      kHeaderBytes + kBrickHeaderBytes * bricks + 4 * known + kChecksumBytes != size) {
    fail(path, std::to_string(size) + " bytes, not what " + std::to_string(bricks) +
                   " bricks and " + std::to_string(known) + " known voxels take");
  }
  const std::uint64_t stored = load_u64(p + size - kChecksumBytes);
  const std::uint64_t computed = XXH3_64bits(buffer.data(), size - kChecksumBytes);
  if (stored != computed) fail(path, "checksum mismatch: the file is corrupted");

  map3d::TiledOccupancyMap map(params);
  std::size_t q = kHeaderBytes;
  std::uint64_t voxels = 0;
  std::optional<map3d::VoxelKey> previous;
  for (std::uint64_t b = 0; b < bricks; ++b) {
    const map3d::VoxelKey key{load_i32(p + q), load_i32(p + q + 4), load_i32(p + q + 8)};
    if (!map3d::brick_in_key_range(key)) {
      fail(path, "brick " + std::to_string(b) + " lies outside the key range");
    }
    if (previous && !(*previous < key))
      fail(path, "bricks out of order at brick " + std::to_string(b));
    previous = key;
    std::array<std::uint64_t, kMaskWords> mask;
    std::uint64_t n = 0;
    for (int w = 0; w < kMaskWords; ++w) {
      mask[static_cast<std::size_t>(w)] = load_u64(p + q + 12 + 8 * w);
      n += static_cast<std::uint64_t>(std::popcount(mask[static_cast<std::size_t>(w)]));
    }
    q += kBrickHeaderBytes;
    if (n == 0) fail(path, "brick " + std::to_string(b) + " holds no voxel");
    if (voxels + n > known) fail(path, "the bricks hold more voxels than the header counts");
    voxels += n;
    for (int w = 0; w < kMaskWords; ++w) {
      for (std::uint64_t bits = mask[static_cast<std::size_t>(w)]; bits != 0; bits &= bits - 1) {
        const int o = w * 64 + std::countr_zero(bits);
        const float v = load_f32(p + q);
        q += 4;
        if (!(v >= params.clamp_min && v <= params.clamp_max)) {
          fail(path, "a log-odds outside the clamping range in brick " + std::to_string(b));
        }
        const map3d::VoxelKey k = map3d::voxel_in_brick(key, o);
        if (!map3d::in_key_range(k))
          fail(path, "a voxel outside the key range in brick " + std::to_string(b));
        // An unknown voxel starts from 0: the update sets it to v exactly (0 + v, within the
        // clamping range).
        map.update(k, v);
      }
    }
  }
  if (voxels != known) fail(path, "the bricks hold fewer voxels than the header counts");
  return map;
}

}  // namespace burrow::io
