#pragma once

// The storage concept every elevation-map storage implements (DenseGrid, Quadtree,
// CachedQuadtree, TiledTree). Algorithms are written once against it; identical inputs give
// bit-for-bit identical maps on every storage (TiledTree's quantised mode aside, which agrees
// within its quantisation step).

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "burrow/map/cell.h"
#include "burrow/map/cell_index.h"
#include "burrow/map/geometry.h"

namespace burrow::map {

/// One fused measurement addressed to a cell.
struct CellMeasurement {
  CellIndex index;
  HeightMeasurement measurement;
};

/// Bytes a storage uses. Counted as: the storage object itself, plus every heap block it owns at
/// the size the allocator really hands out (glibc: malloc_usable_size plus the 8-byte chunk
/// header), plus container capacity (not size) for vectors and hash tables.
struct MemoryUsage {
  std::size_t bytes = 0;
  std::size_t known_cells = 0;

  double bytes_per_known_cell() const {
    return known_cells == 0 ? 0.0 : static_cast<double>(bytes) / static_cast<double>(known_cells);
  }
};

/// The robot-centric window: the square of cells around the robot that the per-scan processes
/// work on. Storages with a cache keep it for this square; the others only remember it.
struct WindowConfig {
  /// Half the side of the square, metres. The default covers the 10 m range of the paper's
  /// RGB-D camera plus a 2 m margin, so every cell a cloud can touch is inside.
  double half_extent_m = 12.0;
};

/// Sample of a cell read through a view: `known` false means the cell was never measured (and
/// `height`/`variance` are then 0).
struct CellSample {
  float height = 0.0f;
  float variance = 0.0f;
  bool known = false;
};

/// A read view of a rectangle of the map. The terrain processes go through it; each storage
/// provides the fastest honest implementation it has (plain tree access for Quadtree, the
/// reference grid for CachedQuadtree, the tile list for TiledTree).
template <class V>
concept MapView = requires(const V& v, CellIndex c, std::int32_t i, std::int32_t j0, std::int32_t n,
                           float* h, std::uint8_t* known) {
  { v.box() } -> std::same_as<CellBox>;
  { v.sample(c) } -> std::same_as<CellSample>;
  // Heights and known flags (1 known, 0 unknown; height 0 where unknown) of cells
  // (i, j0) ... (i, j0 + n - 1), which must lie inside box(). With h == nullptr only the known
  // flags are read: processes that need no heights (growing, cost map, frontiers) skip the
  // height loads, which for CachedQuadtree means no dereference of the leaf references.
  {v.read_row(i, j0, n, h, known)};
};

template <class S>
concept ElevationStorage = requires(S& s, const S& cs, CellIndex c, Cell cell, HeightMeasurement m,
                                    std::span<const CellMeasurement> batch, CellBox box) {
  { cs.geometry() } -> std::same_as<const MapGeometry&>;
  { cs.find(c) } -> std::same_as<std::optional<Cell>>;
  { cs.is_known(c) } -> std::same_as<bool>;
  {s.set(c, cell)};     // make a cell known with this value
  {s.fuse(c, m)};       // Kalman-fuse one measurement (first one sets)
  {s.fuse_all(batch)};  // the same for one cloud's measurements
  { cs.known_cells() } -> std::convertible_to<std::size_t>;
  { cs.known_bounds() } -> std::same_as<std::optional<CellBox>>;
  { cs.memory() } -> std::same_as<MemoryUsage>;
  {s.update_window(c)};  // the robot is at c: bring the window up to date
  { cs.window() } -> std::same_as<CellBox>;
  { cs.view(box) } -> MapView;
  {cs.for_each_known([](CellIndex, const Cell&) {})};  // every known cell, any order
  {s.clear()};
};

}  // namespace burrow::map
