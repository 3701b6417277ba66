#pragma once

// The cells a mission's sensor measured, each measurement placed with the robot's true pose:
// what the map would know if the localization did not drift.
//
// Why: coverage compares the map, built with the drifting estimate, with the ground truth cell by
// cell. Where the estimate is 1.4 m off, the map draws a tunnel 1.4 m to the side of the real
// one, and the strip it shifted away counts as missed although the robot drove along it. The
// share of the reachable cells in this set (`observed_coverage` in report.json) says how much the
// robot explored whatever the drift; coverage says how much of that the map holds in the right
// place.

#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "burrow/map/cell_index.h"

namespace burrow::mission {

class ObservedArea {
 public:
  /// Adds the cell (again: no change).
  void mark(map::CellIndex c);
  bool contains(map::CellIndex c) const;
  /// Distinct cells marked.
  std::size_t cells() const { return cells_; }

  /// The set as JSON, for the autosave: {"tile_cells": 64, "tiles": [[ti, tj, "hex"], ...]},
  /// tiles sorted by (ti, tj), each a 64 x 64 bitmap (row i - 64 ti, column j - 64 tj) as 1024
  /// hex digits. from_json throws std::invalid_argument naming what is wrong.
  nlohmann::json to_json() const;
  static ObservedArea from_json(const nlohmann::json& j);

  friend bool operator==(const ObservedArea& a, const ObservedArea& b) {
    return a.cells_ == b.cells_ && a.tiles_ == b.tiles_;
  }

 private:
  static constexpr int kTileShift = 6;  ///< 64 x 64 cells a tile, one 64-bit word a row
  static constexpr std::int32_t kTileCells = std::int32_t{1} << kTileShift;
  using Tile = std::array<std::uint64_t, kTileCells>;
  static std::uint64_t key_of(std::int32_t ti, std::int32_t tj);

  std::unordered_map<std::uint64_t, Tile> tiles_;
  std::size_t cells_ = 0;
};

}  // namespace burrow::mission
