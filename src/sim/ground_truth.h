#pragma once

// The area a robot could reach in a world: what coverage is measured against, and the terrain
// the simulated robot drives on. The world's floor is rasterised at the map resolution with
// the map's own rules (equation (3) with g_max, growing by the robot radius), then flood-filled
// from the start as the planner moves (8-neighbourhood, no corner cutting).
//
// Floor discovery follows the floor connected to the start: from a floor cell, a neighbouring
// cell is probed by a horizontal ray max_step above the floor (a wall or a pillar in between
// makes the neighbour a wall), then a ray down from that height (so a ceiling is never taken as
// floor, and a rise of more than max_step is a wall as well), then a ray up for headroom. A cell
// without floor next to floor cells is a wall: the map sees a wall as cells far higher than the
// floor, so equation (3) counts a wall neighbour as an infinite height difference, and walls
// are grown from like untraversable cells. Storage is per 64 x 64-cell tile, only where floor
// discovery went.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "burrow/map/cell_index.h"
#include "burrow/map/geometry.h"
#include "burrow/sim/world.h"

namespace burrow::sim {

struct GroundTruthConfig {
  double resolution = map::kDefaultResolution;
  double g_max = 0.1;         ///< equation (3), metres between 4-neighbours
  double robot_radius = 0.3;  ///< growing, as terrain::TerrainConfig::robot_radius
  double max_step = 0.1;      ///< the floor may rise this much from cell to cell and be found
  double max_drop = 1.0;      ///< and fall this much
  /// Free height above the floor a cell needs (0: not checked). The map's own ceiling filter is
  /// the robot's clearance (RobotProfile::clearance_m); anything lower over the floor is an
  /// obstacle to it.
  double min_headroom = 0.5;
  std::optional<StartPose> start;       ///< default: the world's start
  std::int64_t max_cells = 40'000'000;  ///< floor cells at most; beyond, truncated() is true
};

class GroundTruth {
 public:
  GroundTruth();
  ~GroundTruth();
  GroundTruth(GroundTruth&&) noexcept;
  GroundTruth& operator=(GroundTruth&&) noexcept;

  const map::MapGeometry& geometry() const { return geometry_; }
  const GroundTruthConfig& config() const { return config_; }

  /// The floor height of a cell that was reached by floor discovery (nothing elsewhere).
  std::optional<float> floor_height(map::CellIndex c) const;
  std::optional<float> floor_height_at(double x, double y) const;
  /// Floor cell that equation (3) and growing leave traversable: where the robot centre may be.
  bool is_traversable(map::CellIndex c) const;
  /// Traversable and connected to the start cell (8-neighbourhood, no corner cutting).
  bool is_reachable(map::CellIndex c) const;

  std::int64_t floor_cells() const { return floor_cells_; }
  std::int64_t traversable_cells() const { return traversable_cells_; }
  std::int64_t reachable_cells() const { return reachable_cells_; }
  double reachable_area_m2() const;
  /// Smallest box holding every floor cell.
  map::CellBox floor_box() const { return floor_box_; }
  /// The cell the flood fill started from: the start's cell, or the nearest traversable cell
  /// within the robot radius + 0.5 m when the start's own cell is not traversable.
  map::CellIndex start_cell() const { return start_cell_; }
  bool start_found() const { return start_found_; }
  bool truncated() const { return truncated_; }  // stopped at max_cells
  std::size_t memory_bytes() const;

  /// Visits every floor cell (floor discovery found floor there), tile by tile (deterministic
  /// order): the world's whole floor surface, e.g. to fill a map with it.
  template <class F>
  void for_each_floor(F&& f) const {
    auto visit = [&f](map::CellIndex c) { f(c); };
    for_each_flagged(kFloor, visit);
  }
  /// Visits every reachable cell, tile by tile (deterministic order).
  template <class F>
  void for_each_reachable(F&& f) const {
    auto visit = [&f](map::CellIndex c) { f(c); };
    for_each_flagged(kReachable, visit);
  }

  /// Bits of a cell's state.
  static constexpr std::uint8_t kFloor = 1;  ///< floor found
  static constexpr std::uint8_t kWall = 2;   ///< probed, no floor reachable from a neighbour
  static constexpr std::uint8_t kSteep = 4;  ///< equation (3) says untraversable
  static constexpr std::uint8_t kGrown = 8;  ///< within the robot radius of kSteep or kWall
  static constexpr std::uint8_t kReachable = 16;
  std::uint8_t flags(map::CellIndex c) const;

  struct Tiles;  ///< the storage (ground_truth.cc)

 private:
  friend GroundTruth compute_ground_truth(const World&, const GroundTruthConfig&);
  template <class F>
  void for_each_flagged(std::uint8_t bit, F& f) const;
  void visit_flagged(std::uint8_t bit, void (*fn)(void*, map::CellIndex), void* ctx) const;

  map::MapGeometry geometry_;
  GroundTruthConfig config_;
  std::unique_ptr<Tiles> tiles_;
  std::int64_t floor_cells_ = 0;
  std::int64_t traversable_cells_ = 0;
  std::int64_t reachable_cells_ = 0;
  map::CellBox floor_box_{};
  map::CellIndex start_cell_{};
  bool start_found_ = false;
  bool truncated_ = false;
};

template <class F>
void GroundTruth::for_each_flagged(std::uint8_t bit, F& f) const {
  auto thunk = [](void* ctx, map::CellIndex c) { (*static_cast<F*>(ctx))(c); };
  visit_flagged(bit, thunk, &f);
}

/// Throws std::invalid_argument for a non-positive resolution, negative g_max, radius, step or
/// drop.
GroundTruth compute_ground_truth(const World& world, const GroundTruthConfig& config);

}  // namespace burrow::sim
