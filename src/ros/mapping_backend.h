#pragma once

// The mapping behind the ROS node, seen through plain C++17 types so that the ROS side (built as
// C++17, see bridge/bag_recorder.h) needs none of the C++20 library headers: an explorer over the
// storage the parameters name, fed one recorded cloud at a time (explore::integrate_recorded, as
// build_offline_map does), and what the node publishes, already laid out as ROS expects.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "burrow/ros/node_params.h"
#include "burrow/sensor/stamped_cloud.h"

namespace burrow::ros {

struct PlanarPose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};
struct Velocity {
  double linear = 0.0, angular = 0.0;
};

/// A layer over the window in nav_msgs/OccupancyGrid layout: x along cell index i, y along j,
/// data row-major over (y, x), origin the window's corner.
struct GridLayer {
  double origin_x = 0.0, origin_y = 0.0, resolution = 0.0;
  std::uint32_t width = 0, height = 0;
  std::vector<std::int8_t> data;
};

struct ExplorationView {
  GridLayer traversability;  ///< 0 traversable, 100 untraversable, -1 unknown
  GridLayer cost;  ///< 0..98 the cost d(n) / cost_weight where traversable after growing, 100
                   /// inside the grown obstacles, -1 unknown
  std::vector<Eigen::Vector2d> frontier_cells;           ///< the window's frontier cell centres
  std::vector<Eigen::Vector2d> cluster_representatives;  ///< of the window's clusters
  std::vector<Eigen::Vector2d> remembered_frontiers;     ///< the global memory
  std::vector<Eigen::Vector2d> goals;                    ///< every decision's goal, oldest first
  std::vector<Eigen::Vector2d> path;                     ///< the path being followed
};

/// One cell as the node publishes it: its centre, fused height and variance.
struct ElevationCell {
  float x = 0.0f, y = 0.0f, height = 0.0f, variance = 0.0f;
};
/// A square of kElevationTileCells x kElevationTileCells cells: cells (ti * n .. ti * n + n - 1,
/// tj * n ...), and every known cell of it.
inline constexpr int kElevationTileCells = 32;
struct ElevationTile {
  std::int32_t ti = 0, tj = 0;
  std::vector<ElevationCell> cells;
};

class MappingBackend {
 public:
  virtual ~MappingBackend() = default;
  /// Throws std::invalid_argument when the cloud cannot be integrated (invalid pose, a position
  /// outside the map); the map is then unchanged.
  virtual void integrate(const sensor::StampedCloud& cloud) = 0;
  /// Exploration: a new goal when due. `robot` is the base's pose if tf has it, otherwise the
  /// last cloud's sensor pose is used.
  virtual void decide(const std::optional<PlanarPose>& robot, double time_s) = 0;
  virtual Velocity command(const PlanarPose& robot) = 0;
  virtual bool finished() const = 0;
  virtual ExplorationView view() const = 0;
  /// The known cells of the window.
  virtual std::vector<ElevationCell> window_cells() const = 0;
  /// The tiles integrate() has written to since the last call, in (ti, tj) order, each with all
  /// its known cells; the next call starts afresh.
  virtual std::vector<ElevationTile> take_changed_tiles() = 0;
  /// Every tile with a known cell, in (ti, tj) order.
  virtual std::vector<ElevationTile> all_tiles() const = 0;
  /// The map and, in exploration mode, the explorer's memory to `path` (ros/node_save.h: the
  /// save there becomes `<path>.previous` first when it checks out); returns "N known cells,
  /// checksum C". Throws on failure, leaving the saves there as they were or the new one
  /// complete.
  virtual std::string save(const std::string& path) = 0;
  virtual std::size_t known_cells() const = 0;
  virtual std::size_t memory_bytes() const = 0;  ///< the storage's (map::MemoryUsage)
  /// Clouds integrated into this map (those of a resumed save included), and the stamp of the
  /// last one integrated; after a resume, the save's until the next cloud.
  virtual std::int64_t clouds() const = 0;
  virtual std::optional<double> last_cloud_stamp() const = 0;
};

/// Throws std::invalid_argument for invalid parameters. With params.resume, the map (and the
/// memory) of the save at params.resume_path (else save_path) is loaded first, and `report`, if
/// given, says what was resumed ("" when nothing was saved there: a new map); throws
/// std::runtime_error when files are there and none checks out, std::invalid_argument when the
/// save was made with parameters it cannot be continued with (ros/node_save.h, check_resumable).
std::unique_ptr<MappingBackend> make_mapping_backend(const NodeParams& params,
                                                     std::string* report = nullptr);

}  // namespace burrow::ros
