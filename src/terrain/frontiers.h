#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "burrow/map/storage.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/layers.h"

namespace burrow::terrain {

namespace detail {

/// One row of frontier detection from rows of layers.traversable (`up` or `down` null: the row
/// beyond the box, all unknown; the cells left and right of the row are unknown): 1 where the
/// cell is known, grown is kTraversable and one of its 4-neighbours is unknown.
void frontier_row(const std::uint8_t* up, const std::uint8_t* traversable, const std::uint8_t* down,
                  const std::uint8_t* grown, std::int32_t n, std::uint8_t* frontier);

}  // namespace detail

/// Frontier detection: fills layers.frontier. Known cells, traversable after growing, with at
/// least one unknown 4-neighbour; cells outside the box count as unknown. Which cells are known
/// it takes from layers.traversable (kUnknown or kBridged exactly where the view said unknown:
/// a bridged cell is unknown here), so it reads no map: the view only names the box. Needs
/// grow_obstacles over the same box and map.
template <map::MapView V>
void detect_frontiers(const V& view, TerrainLayers& layers) {
  detail::require_same_box(layers, view.box());
  detail::require_layer(layers, layers.traversable.size(), "traversability");
  detail::require_layer(layers, layers.grown.size(), "grown");
  layers.frontier.resize(layers.cells());
  if (layers.cells() == 0) return;
  const std::int32_t rows = layers.rows();
  const std::int32_t cols = layers.cols();
  const std::uint8_t* t = layers.traversable.data();
  for (std::int32_t r = 0; r < rows; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * cols;
    detail::frontier_row(r > 0 ? t + base - cols : nullptr, t + base,
                         r + 1 < rows ? t + base + cols : nullptr, layers.grown.data() + base, cols,
                         layers.frontier.data() + base);
  }
}

/// A cluster of frontier cells: a possible goal location.
struct FrontierCluster {
  int id = 0;                         ///< index in the list cluster_frontiers returns
  map::CellIndex representative;      ///< the goal location: a member cell
  std::vector<map::CellIndex> cells;  ///< row-major order
};

/// Frontier clustering over layers.frontier: the 8-connected components of frontier cells with at
/// least config.frontier_min_cells cells, each split until no cluster has more than
/// config.cluster_max_size cells. A cluster that is too
/// large is cut in two equal halves across the longer side of its bounding box (at the median
/// cell along that axis) and each half is split again into its own connected components, so
/// clusters are connected and of similar size. The representative is the member nearest to the
/// cluster's centroid (ties: the first in row-major order); every member is a frontier cell and
/// hence known and traversable after growing, so the robot can stand on it. Clusters are ordered
/// by their first cell in row-major order. Reads no map: it works on the frontier layer.
std::vector<FrontierCluster> cluster_frontiers(const TerrainLayers& layers,
                                               const TerrainConfig& config);

/// cluster_frontiers with scratch space kept from one call to the next (a mark per layer cell
/// and the cell lists), so that a run per cloud allocates only the clusters it returns. The
/// result is cluster_frontiers'. Keep one per pipeline; not thread-safe.
class FrontierClusterer {
 public:
  std::vector<FrontierCluster> cluster(const TerrainLayers& layers, const TerrainConfig& config);

 private:
  /// Cells are keys (row << 32) | column within the layers' box, so that key order is row-major
  /// order and no division recovers a row or a column.
  using Key = std::uint64_t;
  /// `whole`: the range is the whole frontier, whose components below min_size_ are dropped
  /// (the parts of a larger component are kept whatever their size).
  void split(std::size_t begin, std::size_t end, bool whole = false);
  std::size_t components(std::size_t begin, std::size_t end);
  void halve(std::size_t begin, std::size_t end);

  std::int64_t rows_ = 0;
  std::int64_t cols_ = 0;
  std::size_t max_size_ = 0;
  std::size_t min_size_ = 1;
  /// Per layer cell: values below generation_ are stale; components() uses generation_ + 1 for
  /// the cells of its range and the values after that as their component labels.
  std::vector<std::uint32_t> mark_;
  std::uint32_t generation_ = 0;
  std::vector<std::size_t> counts_;  ///< per component, for the counting sort
  std::vector<Key> cells_;           ///< the frontier, rearranged in place into finished groups
  std::vector<Key> scratch_;         ///< the flood fill's queue, then the rearranged range
  std::vector<std::size_t> bounds_;  ///< a stack of component boundaries, shared by the levels
  std::vector<std::pair<std::size_t, std::size_t>> groups_;  ///< [begin, end) in cells_
};

}  // namespace burrow::terrain
