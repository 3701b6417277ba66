#pragma once

// burrow's saved 3D occupancy map (.burrow3d): a checksummed, little-endian snapshot of a
// map3d::TiledOccupancyMap (every known voxel's log-odds, bit for bit, and the sensor model it
// was built with), written atomically.
//
// Layout, version 1 (all integers and floats little-endian):
//   offset  size  field
//        0     8  magic "\x89BURR3D\n" (a high byte and a newline, as the 2.5D map file's)
//        8     4  endianness marker 0x01020304 (stored as 04 03 02 01)
//       12     4  format version (1)
//       16     8  resolution, metres per voxel (float64)
//       24     8  max_range, metres (float64; negative: unlimited)
//       32    20  hit, miss, clamp_min, clamp_max, occupied_threshold (float32 log-odds each)
//       52     4  brick side, voxels (8)
//       56     8  known voxel count N
//       64     8  brick count B
//       72        B bricks sorted by (bz, by, bx) ascending (map3d::VoxelKey's order), each:
//                   int32 bx, by, bz       brick coordinate: voxels (8 bx .. 8 bx + 7, ...)
//                   uint64 known[8]        bit o % 64 of word o / 64 set for a known voxel, o =
//                                          x + 8 y + 64 z within the brick (offset_in_brick)
//                   float32 log_odds[n]    n = popcount(known) > 0, in increasing bit order
//   72 + 76 B + 4 N   8  XXH3-64 (seed 0) of every byte before it
// So the size is exactly 80 + 76 B + 4 N bytes, which the reader checks before it trusts a
// count. The same map always gives the same bytes.
//
// What a file may hold: log-odds finite and within [clamp_min, clamp_max] (what the sensor
// model's updates produce); the reader refuses anything else.

#include <cstdint>
#include <filesystem>

#include "burrow/io/npy.h"  // FormatError
#include "burrow/map3d/tiled_occupancy_map.h"

namespace burrow::io {

inline constexpr std::uint32_t kMap3dFileVersion = 1;

/// Writes `map` to `path` atomically (the old file, if any, stays intact unless the new one is
/// complete on disk); returns the file's checksum. Throws std::runtime_error naming the file
/// when it cannot be written.
std::uint64_t save_map3d(const map3d::TiledOccupancyMap& map, const std::filesystem::path& path);

/// The map a file holds, its sensor model included. Throws FormatError naming the file and what
/// is wrong: missing, wrong magic or byte order, an unsupported version, a size its counts do
/// not give, a checksum mismatch, bricks out of order or out of range, a log-odds outside the
/// clamping range. Never reads past the file's bytes.
map3d::TiledOccupancyMap load_map3d(const std::filesystem::path& path);

}  // namespace burrow::io
