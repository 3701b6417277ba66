#pragma once

#include <cstdint>

#include "burrow/map/storage.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/distance_transform.h"
#include "burrow/terrain/layers.h"

namespace burrow::terrain {

namespace detail {

/// One row of growing: distance[k] = sqrt(squared[k]) * resolution (+inf stays +inf); grown is
/// kUnknown where traversable is kUnknown, else (known or bridged) kUntraversable where squared
/// <= limit, else kTraversable.
void grow_row(const double* squared, const std::uint8_t* traversable, std::int32_t n,
              double resolution, std::int64_t limit, float* distance, std::uint8_t* grown);

/// One row of the cost map: obstacle_cost(distance) where grown is kTraversable and the cell is
/// known or bridged (traversable is not kUnknown), NaN elsewhere.
void cost_row(const float* distance, const std::uint8_t* grown, const std::uint8_t* traversable,
              std::int32_t n, const TerrainConfig& config, float* cost);

}  // namespace detail

/// Growing the untraversable areas: one Felzenszwalb-Huttenlocher distance transform from the
/// untraversable cells of layers.traversable fills layers.distance (metres, for every cell of
/// the box, known or not) and layers.grown (known cells within the robot radius of an
/// untraversable cell centre become untraversable; bridged cells are grown as known ones). Which
/// cells are known it takes from layers.traversable (kUnknown or kBridged exactly where the view
/// said unknown), so it reads no map: the view only names the box. Needs assess_traversability
/// over the same box and map. `edt` keeps the transform's buffers between calls.
template <map::MapView V>
void grow_obstacles(const V& view, const TerrainConfig& config, TerrainLayers& layers,
                    DistanceTransform& edt, DistanceTransformStats* stats = nullptr) {
  detail::require_same_box(layers, view.box());
  detail::require_layer(layers, layers.traversable.size(), "traversability");
  layers.distance.resize(layers.cells());
  layers.grown.resize(layers.cells());
  if (layers.cells() == 0) return;
  const std::int32_t rows = layers.rows();
  const std::int32_t cols = layers.cols();
  edt.compute(layers.traversable.data(), kUntraversable, rows, cols, stats);
  const std::int64_t limit = grow_limit_squared_cells(config);
  for (std::int32_t r = 0; r < rows; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * cols;
    detail::grow_row(edt.squared().data() + base, layers.traversable.data() + base, cols,
                     config.resolution, limit, layers.distance.data() + base,
                     layers.grown.data() + base);
  }
}

template <map::MapView V>
void grow_obstacles(const V& view, const TerrainConfig& config, TerrainLayers& layers) {
  DistanceTransform edt;
  grow_obstacles(view, config, layers, edt);
}

/// Cost map building: layers.cost from layers.distance (see obstacle_cost) for the cells that
/// are known and traversable after growing; NaN elsewhere. Known as for grow_obstacles (from
/// layers.traversable; the view only names the box). Needs grow_obstacles over the same box.
template <map::MapView V>
void build_cost_map(const V& view, const TerrainConfig& config, TerrainLayers& layers) {
  detail::require_same_box(layers, view.box());
  detail::require_layer(layers, layers.traversable.size(), "traversability");
  detail::require_layer(layers, layers.grown.size(), "grown");
  detail::require_layer(layers, layers.distance.size(), "distance");
  layers.cost.resize(layers.cells());
  if (layers.cells() == 0) return;
  const std::int32_t cols = layers.cols();
  for (std::int32_t r = 0; r < layers.rows(); ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * cols;
    detail::cost_row(layers.distance.data() + base, layers.grown.data() + base,
                     layers.traversable.data() + base, cols, config, layers.cost.data() + base);
  }
}

}  // namespace burrow::terrain
