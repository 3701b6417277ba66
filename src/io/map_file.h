#pragma once

// burrow's saved-map file (.bmap): a storage-independent, checksummed, little-endian snapshot of
// an elevation map, written atomically, loadable into any storage.
//
// Layout, version 1 (all integers and floats little-endian):
//   offset  size  field
//        0     8  magic "\x89BURROW\n" (a high byte and a newline, so that text-mode transfers and
//                 7-bit channels, which corrupt binary files, are caught at once, as PNG does)
//        8     4  endianness marker 0x01020304 (stored as 04 03 02 01; a big-endian writer would
//                 store 01 02 03 04, which the reader recognises and names)
//       12     4  format version (1)
//       16     8  resolution, metres per cell (float64)
//       24     8  known cell count N
//       32     8  tile count T
//       40    16  bounds of the known cells, inclusive: min i, min j, max i, max j (int32 each;
//                 all zero when N = 0)
//       56     4  tile side, cells (8)
//       60     4  flags (0; reserved for later versions)
//       64        T tiles, sorted by (ti, tj) ascending as signed integers, each:
//                   int32 ti, int32 tj       tile coordinate: cells (8 ti .. 8 ti + 7, 8 tj .. +7)
//                   uint64 known             bit (i - 8 ti) * 8 + (j - 8 tj) set for a known cell
//                   float32 height[n]        n = popcount(known) > 0, in increasing bit order
//                   float32 variance[n]      same order
//   64 + 16 T + 8 N   8  XXH3-64 (seed 0) of every byte before it
// So the size is exactly 72 + 16 T + 8 N bytes, which the reader checks before it trusts any
// count. The same content always gives the same bytes, whichever storage wrote it.
//
// What a file may hold: heights finite, variances finite and >= 0 (what fusing valid
// measurements produces). save_map() refuses anything else rather than write a file that
// load_map_into() would reject.

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "burrow/io/npy.h"  // FormatError
#include "burrow/map/cell.h"
#include "burrow/map/cell_index.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/storage.h"

namespace burrow::io {

inline constexpr std::uint32_t kMapFileVersion = 1;

/// What a map file holds, from its header, and whether its checksum matches.
struct MapFileInfo {
  std::filesystem::path path;
  std::uint32_t version = 0;
  double resolution = 0.0;
  std::uint64_t known_cells = 0;
  std::uint64_t tiles = 0;
  /// Half-open box of the known cells (nothing when the map is empty). A cell at index INT32_MAX
  /// widens it only up to max = INT32_MAX, as the storages' known_bounds() do.
  std::optional<map::CellBox> bounds;
  std::uint64_t file_size = 0;
  std::uint64_t stored_checksum = 0;
  std::uint64_t computed_checksum = 0;
  bool checksum_ok = false;
};

/// Reads the header and checksums the file in chunks (memory use is constant, whatever the file
/// size). Throws FormatError naming the file for anything wrong with the file's identity or size
/// (missing, wrong magic, wrong endianness, unsupported version, impossible counts, truncated,
/// trailing bytes); a checksum mismatch is reported in checksum_ok, not thrown, so that a tool
/// can say what a damaged file claims to hold. The tiles themselves are not validated here
/// (load_map_into does that).
MapFileInfo read_map_info(const std::filesystem::path& path);

namespace map_file_detail {

inline constexpr int kTileShift = 3;
inline constexpr int kTileSide = 1 << kTileShift;
inline constexpr std::size_t kHeaderBytes = 64;
inline constexpr std::size_t kTileHeaderBytes = 16;
inline constexpr std::size_t kCellBytes = 8;  ///< float32 height + float32 variance
inline constexpr std::size_t kChecksumBytes = 8;

inline std::uint64_t tile_key(std::int32_t ti, std::int32_t tj) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ti)) << 32) |
         static_cast<std::uint32_t>(tj);
}
inline unsigned cell_bit(map::CellIndex c) {
  return (static_cast<unsigned>(c.i & (kTileSide - 1)) << kTileShift) |
         static_cast<unsigned>(c.j & (kTileSide - 1));
}

inline void store_u32(std::byte* p, std::uint32_t v) {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &v, 4);
  } else {
    for (int k = 0; k < 4; ++k) p[k] = static_cast<std::byte>(v >> (8 * k));
  }
}
inline std::uint32_t load_u32(const std::byte* p) {
  std::uint32_t v;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&v, p, 4);
  } else {
    v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(p[k]) << (8 * k);
  }
  return v;
}
inline void store_u64(std::byte* p, std::uint64_t v) {
  store_u32(p, static_cast<std::uint32_t>(v));
  store_u32(p + 4, static_cast<std::uint32_t>(v >> 32));
}
inline std::uint64_t load_u64(const std::byte* p) {
  return load_u32(p) | (static_cast<std::uint64_t>(load_u32(p + 4)) << 32);
}

/// A byte buffer that is not zero-filled: every byte of a map file is written (or read) once,
/// and zero-filling tens of megabytes first would cost as much again.
class ByteBuffer {
 public:
  ByteBuffer() = default;
  explicit ByteBuffer(std::size_t size)
      : data_(std::make_unique_for_overwrite<std::byte[]>(size)), size_(size) {}
  std::byte* data() { return data_.get(); }
  const std::byte* data() const { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  std::unique_ptr<std::byte[]> data_;
  std::size_t size_ = 0;
};

/// A finite height and a finite, non-negative variance: what a file may hold.
inline bool is_storable(const map::Cell& v) {
  return std::isfinite(v.height) && std::isfinite(v.variance) && v.variance >= 0.0f;
}

/// Builds a map file in memory from two passes over the known cells: the first collects the
/// tiles and their known masks, layout() sorts them and places every tile in the file, the
/// second writes each cell's values straight to its final position. The buffer is the file
/// itself (72 + 16 T + 8 N bytes) plus a tile table of 24 bytes a tile and its hash index.
class MapFileWriter {
 public:
  explicit MapFileWriter(double resolution);

  /// Pass 1: every known cell exactly once, any order.
  void count(map::CellIndex c) {
    const std::uint64_t key = tile_key(c.i >> kTileShift, c.j >> kTileShift);
    // Storages visit neighbouring cells together, so the last tile answers most calls.
    if (key != last_key_) {
      last_ = find_or_insert(key);
      last_key_ = key;
    }
    tiles_[last_].known |= std::uint64_t{1} << cell_bit(c);
  }

  /// Between the passes: sorts the tiles and allocates the file.
  void layout();

  /// Pass 2: the same cells again, any order, with their values. Throws std::invalid_argument
  /// for a cell a file may not hold (see is_storable) or one pass 1 did not see.
  void put(map::CellIndex c, const map::Cell& v) {
    const std::uint64_t key = tile_key(c.i >> kTileShift, c.j >> kTileShift);
    if (key != last_key_) {
      last_ = find(key, c);
      last_key_ = key;
    }
    const Tile& t = tiles_[last_];
    const std::uint64_t bit = std::uint64_t{1} << cell_bit(c);
    if (!(t.known & bit) || !is_storable(v)) reject(c, v);
    const auto rank = static_cast<std::size_t>(std::popcount(t.known & (bit - 1)));
    const auto n = static_cast<std::size_t>(std::popcount(t.known));
    std::byte* cells = buffer_.data() + t.offset + kTileHeaderBytes;
    store_u32(cells + 4 * rank, std::bit_cast<std::uint32_t>(v.height));
    store_u32(cells + 4 * (n + rank), std::bit_cast<std::uint32_t>(v.variance));
    ++written_;
  }

  /// Fills in the checksum and writes the file atomically (the old file, if any, stays intact
  /// unless the new one is complete on disk); returns the checksum (MapFileInfo::stored_checksum).
  /// Throws std::runtime_error naming the file, and std::logic_error when pass 2 did not put as
  /// many cells as pass 1 counted.
  std::uint64_t commit(const std::filesystem::path& path);

 private:
  struct Tile {
    std::int32_t ti = 0;
    std::int32_t tj = 0;
    std::uint64_t known = 0;
    std::size_t offset = 0;  ///< of the tile's record in buffer_
  };
  /// No real tile has coordinate INT32_MAX (tile coordinates are below 2^28).
  static constexpr std::uint64_t kNoKey = std::uint64_t{0x7fffffff} << 32;

  std::uint32_t find_or_insert(std::uint64_t key);
  std::uint32_t find(std::uint64_t key, map::CellIndex c) const;
  void rebuild_index();
  [[noreturn]] void reject(map::CellIndex c, const map::Cell& v) const;

  double resolution_;
  std::vector<Tile> tiles_;
  /// Open addressing, linear probing, power-of-two capacity, at most half full.
  std::vector<std::uint64_t> slot_key_;
  std::vector<std::uint32_t> slot_tile_;
  std::uint64_t last_key_ = kNoKey;
  std::uint32_t last_ = 0;
  std::uint64_t known_cells_ = 0;
  std::uint64_t written_ = 0;  ///< cells put in pass 2
  ByteBuffer buffer_;
};

/// A map file read into memory and fully validated: identity, sizes, checksum, every tile
/// (coordinates in range and strictly increasing, non-empty masks, storable values) and the
/// header's counts and bounds against the tiles. Built by read_map_file().
class LoadedMapFile {
 public:
  const MapFileInfo& info() const { return info_; }

  /// f(CellIndex, const Cell&) for every cell in the file, in file order (by tile).
  template <class F>
  void for_each_cell(F&& f) const {
    const std::byte* p = bytes_.data() + kHeaderBytes;
    for (std::uint64_t t = 0; t < info_.tiles; ++t) {
      const auto ti = static_cast<std::int32_t>(load_u32(p));
      const auto tj = static_cast<std::int32_t>(load_u32(p + 4));
      const std::uint64_t known = load_u64(p + 8);
      const auto n = static_cast<std::size_t>(std::popcount(known));
      const std::byte* heights = p + kTileHeaderBytes;
      const std::byte* variances = heights + 4 * n;
      // Built in unsigned arithmetic: 8 * ti overflows nothing for |ti| < 2^28, but stays
      // clear of signed-shift questions.
      const auto i0 = static_cast<std::int32_t>(static_cast<std::uint32_t>(ti) << kTileShift);
      const auto j0 = static_cast<std::int32_t>(static_cast<std::uint32_t>(tj) << kTileShift);
      std::size_t r = 0;
      for (std::uint64_t m = known; m != 0; m &= m - 1, ++r) {
        const auto k = static_cast<unsigned>(std::countr_zero(m));
        f(map::CellIndex{i0 + static_cast<std::int32_t>(k >> kTileShift),
                         j0 + static_cast<std::int32_t>(k & (kTileSide - 1))},
          map::Cell{std::bit_cast<float>(load_u32(heights + 4 * r)),
                    std::bit_cast<float>(load_u32(variances + 4 * r))});
      }
      p = variances + 4 * n;
    }
  }

 private:
  friend LoadedMapFile read_map_file(const std::filesystem::path& path);
  MapFileInfo info_;
  ByteBuffer bytes_;
};

/// Throws FormatError naming the file and what is wrong (a checksum mismatch included). Never
/// allocates more than the file's size.
LoadedMapFile read_map_file(const std::filesystem::path& path);

/// Throws std::invalid_argument when the file's resolution is not the storage's.
void check_resolution(const MapFileInfo& info, double storage_resolution);

}  // namespace map_file_detail

/// Saves every known cell of `storage` (any storage) to `path`, atomically, and returns the file's
/// checksum (what read_map_info reports as stored_checksum). Throws std::invalid_argument (before
/// touching the file) when a cell holds a non-finite height or a negative or non-finite variance,
/// std::runtime_error naming the file on I/O failure.
template <map::ElevationStorage S>
std::uint64_t save_map(const std::filesystem::path& path, const S& storage) {
  map_file_detail::MapFileWriter writer(storage.geometry().resolution());
  storage.for_each_known([&](map::CellIndex c, const map::Cell&) { writer.count(c); });
  writer.layout();
  storage.for_each_known([&](map::CellIndex c, const map::Cell& v) { writer.put(c, v); });
  return writer.commit(path);
}

/// Replaces the content of `storage` (any storage) with the map in `path`: the storage is
/// cleared, then every cell of the file is set(). The file is validated completely before the
/// storage is touched, so on any error the storage is unchanged. Throws FormatError naming the
/// file and what is wrong with it, std::invalid_argument when the file's resolution differs
/// from the storage's geometry.
template <map::ElevationStorage S>
void load_map_into(const std::filesystem::path& path, S& storage) {
  const map_file_detail::LoadedMapFile file = map_file_detail::read_map_file(path);
  map_file_detail::check_resolution(file.info(), storage.geometry().resolution());
  storage.clear();
  file.for_each_cell([&](map::CellIndex c, const map::Cell& v) { storage.set(c, v); });
}

/// The same for the map whatever its storage.
inline std::uint64_t save_map(const std::filesystem::path& path, const map::ElevationMap& map) {
  return map.visit([&](const auto& s) { return save_map(path, s); });
}
inline void load_map_into(const std::filesystem::path& path, map::ElevationMap& map) {
  map.visit([&](auto& s) { load_map_into(path, s); });
}

/// The map in `path` as a new map of kind `kind` at the file's own resolution: the file is read
/// and validated once, and the errors are load_map_into's.
inline map::ElevationMap load_map(const std::filesystem::path& path, map::StorageKind kind,
                                  const map::WindowConfig& window = {}) {
  const map_file_detail::LoadedMapFile file = map_file_detail::read_map_file(path);
  map::ElevationMap m(kind, map::MapGeometry(file.info().resolution), window);
  m.visit([&](auto& s) {
    file.for_each_cell([&](map::CellIndex c, const map::Cell& v) { s.set(c, v); });
  });
  return m;
}

}  // namespace burrow::io
