#pragma once

// Dense height/variance arrays of a rectangle of a map, in memory or as two float32 .npy files,
// from any storage.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

#include "burrow/map/cell.h"
#include "burrow/map/cell_index.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/storage.h"

namespace burrow::io {

/// The cells of `box` as two row-major float arrays. Element [r][c] (at r * cols + c) is cell
/// (box.min.i + r, box.min.j + c): rows run along the map's i (x) axis, columns along j (y).
/// Unknown cells are NaN in both arrays.
struct MapLayers {
  map::CellBox box;
  std::size_t rows = 0;
  std::size_t cols = 0;
  double resolution = map::kDefaultResolution;  ///< metres per cell
  std::vector<float> height;
  std::vector<float> variance;
  std::size_t known = 0;  ///< number of known cells in the box

  std::size_t offset(std::size_t r, std::size_t c) const { return r * cols + c; }
  bool is_known(std::size_t r, std::size_t c) const { return !std::isnan(height[offset(r, c)]); }
};

/// An all-unknown MapLayers for `box` (an empty box gives 0 x 0). Throws std::length_error when
/// the box is too large to hold densely (more than 2^31 cells, 16 GiB).
MapLayers make_unknown_layers(const map::CellBox& box, double resolution);

/// The cells of `box`, read from any storage.
template <map::ElevationStorage S>
MapLayers extract_layers(const S& storage, const map::CellBox& box) {
  MapLayers out = make_unknown_layers(box, storage.geometry().resolution());
  if (out.height.empty() || storage.known_cells() == 0) return out;
  auto put = [&](map::CellIndex c, const map::Cell& v) {
    const std::size_t k = out.offset(static_cast<std::size_t>(std::int64_t{c.i} - box.min.i),
                                     static_cast<std::size_t>(std::int64_t{c.j} - box.min.j));
    out.height[k] = v.height;
    out.variance[k] = v.variance;
    ++out.known;
  };
  // Whichever is less work: a lookup per cell of the box, or one pass over the known cells
  // (a small box in a large map versus a whole sparse tunnel map).
  if (static_cast<std::uint64_t>(box.cells()) <= storage.known_cells()) {
    for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
      for (std::int32_t j = box.min.j; j < box.max.j; ++j) {
        if (auto v = storage.find(map::CellIndex{i, j})) put({i, j}, *v);
      }
    }
  } else {
    storage.for_each_known([&](map::CellIndex c, const map::Cell& v) {
      if (box.contains(c)) put(c, v);
    });
  }
  return out;
}

/// The whole map: the bounding box of its known cells (0 x 0 when nothing is known).
template <map::ElevationStorage S>
MapLayers extract_layers(const S& storage) {
  return extract_layers(storage, storage.known_bounds().value_or(map::CellBox{}));
}

/// The same for the map whatever its storage.
inline MapLayers extract_layers(const map::ElevationMap& map, const map::CellBox& box) {
  return map.visit([&](const auto& s) { return extract_layers(s, box); });
}
inline MapLayers extract_layers(const map::ElevationMap& map) {
  return map.visit([&](const auto& s) { return extract_layers(s); });
}

/// Writes the two arrays as float32 .npy files of shape (rows, cols), each atomically.
void write_layers_npy(const MapLayers& layers, const std::filesystem::path& height_path,
                      const std::filesystem::path& variance_path);

template <map::ElevationStorage S>
void export_npy(const S& storage, const map::CellBox& box, const std::filesystem::path& height_path,
                const std::filesystem::path& variance_path) {
  write_layers_npy(extract_layers(storage, box), height_path, variance_path);
}

}  // namespace burrow::io
