#pragma once

// ElevationMap: the map as one type, whatever storage holds it. It owns one of the storages
// (TiledTree by default, the one the CLI, the node and the missions use) chosen at run time, and
// answers what every storage answers (cells, bounds, window, memory); the per-cell algorithms
// (fusion, the terrain processes) reach the storage itself through visit(), so they run on the
// concrete type at full speed, once per call instead of once per cell.

#include <cstddef>
#include <optional>
#include <span>
#include <utility>
#include <variant>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/storage.h"
#include "burrow/map/storage_kind.h"
#include "burrow/map/tiled_tree.h"

namespace burrow::map {

class ElevationMap {
 public:
  using Storage = std::variant<TiledTree, DenseGrid, Quadtree, CachedQuadtree>;

  /// An empty map of kind `kind`. Throws std::invalid_argument for a value outside StorageKind.
  explicit ElevationMap(StorageKind kind = StorageKind::kTiled,
                        MapGeometry geometry = MapGeometry{}, WindowConfig window = {})
      : kind_(kind), storage_(make(kind, geometry, window)) {}
  /// Takes over a storage built elsewhere (a loaded map, a test's).
  ElevationMap(TiledTree s)  // NOLINT(google-explicit-constructor): a storage is a map
      : kind_(s.options().quantised ? StorageKind::kTiledQuantised : StorageKind::kTiled),
        storage_(std::move(s)) {}
  ElevationMap(DenseGrid s) : kind_(StorageKind::kGrid), storage_(std::move(s)) {}     // NOLINT
  ElevationMap(Quadtree s) : kind_(StorageKind::kQuadtree), storage_(std::move(s)) {}  // NOLINT
  ElevationMap(CachedQuadtree s)  // NOLINT(google-explicit-constructor)
      : kind_(StorageKind::kCachedQuadtree), storage_(std::move(s)) {}

  StorageKind kind() const { return kind_; }

  /// f(storage) with the concrete storage (TiledTree&, DenseGrid&, ...).
  template <class F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), storage_);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), storage_);
  }

  /// The storage as type S (TiledTree, ...); throws std::bad_variant_access when it is another.
  template <class S>
  const S& as() const {
    return std::get<S>(storage_);
  }

  const MapGeometry& geometry() const {
    return visit([](const auto& s) -> const MapGeometry& { return s.geometry(); });
  }
  std::optional<Cell> find(CellIndex c) const {
    return visit([&](const auto& s) { return s.find(c); });
  }
  bool is_known(CellIndex c) const {
    return visit([&](const auto& s) { return s.is_known(c); });
  }
  std::size_t known_cells() const {
    return visit([](const auto& s) { return static_cast<std::size_t>(s.known_cells()); });
  }
  std::optional<CellBox> known_bounds() const {
    return visit([](const auto& s) { return s.known_bounds(); });
  }
  MemoryUsage memory() const {
    return visit([](const auto& s) { return s.memory(); });
  }
  CellBox window() const {
    return visit([](const auto& s) { return s.window(); });
  }
  /// The robot is at `robot`: the window (and a cache over it) follows.
  void update_window(CellIndex robot) {
    visit([&](auto& s) { s.update_window(robot); });
  }
  void set(CellIndex c, const Cell& value) {
    visit([&](auto& s) { s.set(c, value); });
  }
  void fuse(CellIndex c, const HeightMeasurement& z) {
    visit([&](auto& s) { s.fuse(c, z); });
  }
  void fuse_all(std::span<const CellMeasurement> batch) {
    visit([&](auto& s) { s.fuse_all(batch); });
  }
  void clear() {
    visit([](auto& s) { s.clear(); });
  }
  /// f(CellIndex, const Cell&) for every known cell, in the storage's order.
  template <class F>
  void for_each_known(F&& f) const {
    visit([&](const auto& s) { s.for_each_known(f); });
  }

 private:
  static Storage make(StorageKind kind, const MapGeometry& geometry, const WindowConfig& window) {
    switch (kind) {
      case StorageKind::kTiled:
        return TiledTree(geometry, window);
      case StorageKind::kTiledQuantised:
        return TiledTree(geometry, window, TiledTreeOptions{.quantised = true});
      case StorageKind::kGrid:
        return DenseGrid(geometry, window);
      case StorageKind::kQuadtree:
        return Quadtree(geometry, window);
      case StorageKind::kCachedQuadtree:
        return CachedQuadtree(geometry, window);
    }
    throw std::invalid_argument("ElevationMap: storage kind " +
                                std::to_string(static_cast<int>(kind)) + " does not exist");
  }

  StorageKind kind_;
  Storage storage_;
};

/// Builds an empty storage of kind `k` and returns f(storage) with the concrete storage, for code
/// that keeps the storage to itself (benchmarks). Throws std::invalid_argument as ElevationMap.
template <class F>
decltype(auto) with_storage(StorageKind k, const MapGeometry& geometry, const WindowConfig& window,
                            F&& f) {
  ElevationMap map(k, geometry, window);
  return map.visit(std::forward<F>(f));
}

}  // namespace burrow::map
