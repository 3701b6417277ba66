#pragma once

// A scripted tour of a world for long runs (the soak): successive far targets on the reachable
// floor, drawn from a seeded generator, and paths to them planned on the ground truth (not on
// the robot's map), so the robot can drive any distance however the explorer would have fared.
// Crossing the world again and again, the robot re-enters tunnels it has mapped as well as new
// ones.
//
// The planner is A* over the reachable cells (8-neighbourhood, no corner cutting: the ground
// truth's own connectivity, so every reachable cell can be reached from every other). It keeps
// its own compact index of those cells instead of the terrain planner's dense layers: a world
// like `network` has ~2 million reachable cells in a 7 300 x 7 300-cell box, and dense layers
// over the box would take gigabytes. A step costs its length times 1 + wall_penalty (1 - c / C)
// where c is the cell's clearance (distance to the nearest cell that is not reachable, capped
// at C = clearance_m), so paths keep to the middle of tunnels where there is room.

#include <cstdint>
#include <optional>
#include <vector>

#include "burrow/map/cell_index.h"
#include "burrow/map/geometry.h"
#include "burrow/sim/ground_truth.h"

namespace burrow::sim {

struct TourConfig {
  std::uint64_t seed = 1;
  /// A target is the farthest (straight line) of this many reachable cells drawn at random: far
  /// targets make long crossings of the world rather than short hops.
  int candidates = 8;
  double clearance_m = 1.0;   ///< C above
  double wall_penalty = 2.0;  ///< a step at zero clearance costs 1 + this times its length
  /// The cell path is reduced to waypoints (Douglas-Peucker within this distance), keeping only
  /// straight segments whose every point has at least min_segment_clearance_m of clearance (in
  /// narrow places every cell stays a waypoint), so a follower that cuts corners by a few
  /// centimetres stays on reachable cells.
  double simplify_tolerance_m = 0.15;
  double min_segment_clearance_m = 0.3;
};

/// Throws std::invalid_argument naming the field for a value out of range.
void validate(const TourConfig& config);

class Tour {
 public:
  /// Indexes the reachable cells of `truth` (a copy: the tour does not keep the truth). Throws
  /// std::invalid_argument for an invalid config or a truth without reachable cells.
  Tour(const GroundTruth& truth, const TourConfig& config);

  std::size_t cells() const { return cells_.size(); }
  const TourConfig& config() const { return config_; }
  const map::MapGeometry& geometry() const { return geometry_; }

  bool is_reachable(map::CellIndex c) const { return find(c) >= 0; }
  /// Metres from the centre of reachable cell c to the nearest cell that is not reachable,
  /// capped at clearance_m (8-neighbourhood chamfer distance; a cell beside a wall has one cell).
  /// NaN for a cell that is not reachable.
  double clearance_m(map::CellIndex c) const;

  /// The reachable cell nearest to p (straight line between centres) within radius_m.
  std::optional<map::CellIndex> nearest_reachable(map::Point2 p, double radius_m) const;

  /// The next target: the farthest from `from` of config.candidates reachable cells drawn from
  /// the tour's generator. The sequence depends only on the seed and the `from` points.
  map::CellIndex next_target(map::Point2 from);

  struct Path {
    bool found = false;
    std::vector<map::CellIndex> cells;   ///< from start to goal inclusive, 8-connected
    std::vector<map::Point2> waypoints;  ///< the simplified path, start's centre excluded
    double length_m = 0.0;               ///< of the cell path
    double cost = 0.0;                   ///< A* cost (see above)
    std::int64_t expansions = 0;
  };
  /// The cheapest path from `start` to `goal` over reachable cells (not found when either is not
  /// reachable).
  Path plan(map::CellIndex start, map::CellIndex goal);

  /// The cost of a step from cell a to its 8-neighbour b (b reachable), as plan() prices it.
  double step_cost(map::CellIndex a, map::CellIndex b) const;

 private:
  std::int32_t find(map::CellIndex c) const;  ///< index into cells_, -1 when not reachable
  void compute_clearance();
  std::vector<map::Point2> simplify(const std::vector<map::CellIndex>& path) const;
  bool segment_clear(map::Point2 a, map::Point2 b) const;
  std::uint64_t next_random();

  TourConfig config_;
  map::MapGeometry geometry_;
  /// Reachable cells sorted by (i, j); row_begin_[i - row0_] is the first of row i.
  std::vector<map::CellIndex> cells_;
  std::vector<std::uint32_t> row_begin_;
  std::int32_t row0_ = 0;
  std::vector<float> clearance_cells_;  ///< per cell of cells_, in cells, capped
  float clearance_cap_cells_ = 1.0f;
  std::uint64_t rng_;
  /// A* buffers, kept between plans (reset by stamping).
  std::uint32_t stamp_ = 0;
  std::vector<std::uint32_t> seen_;
  std::vector<std::uint32_t> closed_;
  std::vector<double> g_;
  std::vector<std::int32_t> parent_;
  struct OpenEntry {
    double f;
    std::int32_t k;
  };
  std::vector<OpenEntry> open_;
};

}  // namespace burrow::sim
