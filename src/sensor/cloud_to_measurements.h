#pragma once

// From one point cloud and the sensor pose to one height measurement per map cell: the
// "points that do not belong to the top modelled surface are filtered out" step of the paper
// (section 3), whose output is fused into the map with equations (1)-(2).

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "burrow/map/geometry.h"
#include "burrow/map/storage.h"
#include "burrow/sensor/noise_model.h"
#include "burrow/sensor/point_cloud.h"

namespace burrow::sensor {

/// A cloud's points without their owner: a PointCloud's, or another buffer of x y z floats laid
/// out as Vector3f (a numpy float32 array of shape (N, 3) in C order, say), read in place.
using PointSpan = std::span<const Eigen::Vector3f>;

/// What counts as the top modelled surface. In a tunnel the sensor also sees the ceiling and
/// overhangs; those points would pull the cell heights up to the roof, so they are dropped.
/// A gap or clearance of +infinity switches its test off.
///
/// (d) Free space below a point, for a spinning lidar: its rays are split into columns, each taken
/// as one vertical plane through the sensor. In an organised scan (ScanLayout) a column is a
/// firing; otherwise the azimuth (about the sensor's z axis) is split into azimuth_columns
/// columns and a point goes to the nearest, floor(atan2(y, x) * columns / 2 pi + 0.5) mod
/// columns (the simulated lidar's firings lie at the centres of its azimuth steps, so both give
/// its points the same column). A point is dropped when a ray of its column that reaches farther
/// passes more than gap_m below it at its horizontal distance: there is free space under the
/// point, so it is a ceiling or an overhang, not the top of the ground. Tests (a)-(c) miss the
/// ceiling of a tunnel that falls away beyond a crest: there it lies below the robot's
/// clearance, the floor under it is out of the sensor's sight, and alone the ceiling would be
/// mapped as a surface that closes the tunnel
/// (HeightMeasurementBuilder.CeilingBeyondACrestIsDroppedByTheRayBelowIt,
/// tests/sensor/cloud_to_measurements_test.cc). The rays that prove the space free are the
/// shallow downward beams that pass under it and return nothing within the sensor's range; a
/// point beyond the noise model's maximum range is taken as such a ray (free up to the maximum
/// range), as a driver that keeps its no-return beams can deliver them. Every point with finite
/// coordinates at least the minimum range from the sensor is a ray.
struct FreeSpaceBelowTest {
  /// Columns over 360 degrees for a cloud that is not organised: the lidar's azimuth steps, so
  /// each firing is one column. Points are put in the nearest column.
  int azimuth_columns = 1024;
  /// How far below the point (metres, in the sensor frame) a farther ray must pass.
  double gap_m = 0.5;
  /// How much farther (horizontally) than the point the ray must reach. Range noise moves points
  /// along their rays by centimetres: on a vertical wall, whose points all lie at one distance in
  /// a column, a lower beam measured a centimetre long "passes under" the beams more than gap_m
  /// above it, and 0 lets the test drop those. It cannot drop the wall's points within gap_m of
  /// its lowest point seen (a ray passing under them would have to pass through the wall), so a
  /// wall stays an obstacle at least that high
  /// (HeightMeasurementBuilder.FreeSpaceTestKeepsWallsAndFloor,
  /// tests/sensor/cloud_to_measurements_test.cc). A margin would instead leave ceilings standing
  /// over the sparse lidar rings on a slope, hence 0 (see docs/exploration.md, section 'The
  /// rules').
  double reach_margin_m = 0.0;
};

struct SurfaceFilterConfig {
  /// Height of the sensor above the robot's base (its ground contact), metres. The robot base
  /// height in the map frame is taken as pose.translation().z() - sensor_height_m.
  double sensor_height_m = 0.3;
  /// (a) Points higher than base + clearance_m are above the robot (ceiling, overhangs it passes
  /// under).
  double clearance_m = 1.5;
  /// (b) Points more than this above the lowest point of their cell (in this cloud) are an
  /// overhang above the floor. Unset: clearance_m.
  std::optional<double> cell_gap_m;
  /// (c) Points more than this above the height the map already holds for their cell are an
  /// overhang above a floor seen before (now perhaps occluded). Unset: clearance_m.
  std::optional<double> map_gap_m;

  /// (d) Unset: off (a camera's columns are not vertical planes through it).
  std::optional<FreeSpaceBelowTest> free_space_below;

  double effective_cell_gap_m() const { return cell_gap_m.value_or(clearance_m); }
  double effective_map_gap_m() const { return map_gap_m.value_or(clearance_m); }
  /// Why the values are unusable (NaN, infinite mounting height, negative gap), or nothing.
  std::optional<std::string> validation_error() const;
};

/// What happened to the points of one cloud. Each dropped point is counted once, by the first
/// test it fails, in the order the fields are listed; so
///   points_in = non_finite + out_of_range + above_clearance + outside_map + over_free_space
///               + above_cell_floor + above_map_surface + points_used.
struct MeasurementStats {
  std::size_t points_in = 0;
  std::size_t non_finite = 0;         ///< a NaN or infinite coordinate (no return)
  std::size_t out_of_range = 0;       ///< range outside the noise model's [min, max]
  std::size_t above_clearance = 0;    ///< (a) above the robot's clearance height
  std::size_t outside_map = 0;        ///< beyond the 32-bit index range (or float heights)
  std::size_t over_free_space = 0;    ///< (d) a farther ray of its column passes below it
  std::size_t above_cell_floor = 0;   ///< (b) too far above the lowest point of its cell
  std::size_t above_map_surface = 0;  ///< (c) too far above the map's height of its cell
  std::size_t points_used = 0;        ///< passed every test (the highest per cell is measured)
  std::size_t cells_measured = 0;     ///< = the number of measurements

  friend bool operator==(const MeasurementStats&, const MeasurementStats&) = default;
};

/// The measurements of one cloud: at most one per cell, sorted by (i, then j), so every storage
/// fuses the same sequence. Every measurement satisfies map::is_valid.
struct MeasurementBatch {
  std::vector<map::CellMeasurement> measurements;
  MeasurementStats stats;
};

/// Non-owning reference to "the height the map holds for cell c, if known": any callable
/// std::optional<float>(map::CellIndex). Like a string_view it must not outlive the callable;
/// passing a lambda straight into build() is fine. Default-constructed, it knows no cell.
class MapHeightLookup {
 public:
  MapHeightLookup() = default;
  template <class F>
  requires(!std::same_as<std::remove_cvref_t<F>, MapHeightLookup> &&
           std::is_invocable_r_v<std::optional<float>, const F&, map::CellIndex>)
      MapHeightLookup(const F& f)  // NOLINT(google-explicit-constructor): a lambda converts
      : object_(&f), call_([](const void* o, map::CellIndex c) -> std::optional<float> {
          return (*static_cast<const F*>(o))(c);
        }) {}

  explicit operator bool() const { return call_ != nullptr; }
  std::optional<float> operator()(map::CellIndex c) const {
    return call_ ? call_(object_, c) : std::nullopt;
  }

 private:
  const void* object_ = nullptr;
  std::optional<float> (*call_)(const void*, map::CellIndex) = nullptr;
};

/// Turns clouds into per-cell height measurements. Holds scratch buffers that are reused from one
/// cloud to the next (no allocation once they have grown to the typical cloud), so keep one per
/// sensor stream. Not thread-safe; one instance per thread.
///
/// Per cloud: each point is transformed into the map frame (SE(3), in double), dropped when it is
/// not finite, outside the sensor's range, above the robot's clearance (a), outside the index
/// range or over free space (d, when on); the rest are binned by MapGeometry::try_index_of. Within
/// a cell, points more than the cell gap above the cell's lowest point (b) or more than the map gap
/// above the map's height (c) are dropped, and the highest remaining point becomes the measurement,
/// its variance the noise model's at that point's range (on equal heights, the shorter range wins).
class HeightMeasurementBuilder {
 public:
  /// Above this many cells in the bounding box of a cloud's cells, the dense scratch grid (4 bytes
  /// a cell, kept between calls) gives way to sorting the points by cell. 2^21 cells (8 MiB) is a
  /// square of 1448 cells: a 30 m lidar scan down to 4 cm cells, or a 54 m one at 7.5 cm.
  static constexpr std::int64_t kDefaultMaxScratchCells = std::int64_t{1} << 21;
  /// Above this many points, a cloud whose cells fit the dense scratch grid is streamed: three
  /// passes over the cloud (bounds, cell floors, measurements), each transforming the points
  /// again, instead of one pass that keeps a 24-byte copy of every point. So a 10-million-point
  /// cloud costs the scratch grid and one record per touched cell, not 240 MB of copies.
  static constexpr std::size_t kDefaultStreamingPoints = std::size_t{1} << 20;

  /// Throws std::invalid_argument when the noise model or the filter config is unusable.
  explicit HeightMeasurementBuilder(map::MapGeometry geometry, NoiseModel noise = {},
                                    SurfaceFilterConfig filter = {},
                                    std::int64_t max_scratch_cells = kDefaultMaxScratchCells,
                                    std::size_t streaming_points = kDefaultStreamingPoints);

  /// The measurements of `cloud` taken from `pose`, with `map_height` for test (c) (empty: the
  /// map knows nothing yet); `layout` says how an organised lidar scan orders its points (test
  /// (d) then takes its firings for columns). The result lives in this builder and stays valid
  /// until the next build(). Throws std::invalid_argument, with pose_error's reason, for an
  /// invalid pose, and for a layout whose beams do not divide the cloud's size.
  const MeasurementBatch& build(PointSpan cloud, const Pose& pose, MapHeightLookup map_height = {},
                                ScanLayout layout = {});
  const MeasurementBatch& build(const PointCloud& cloud, const Pose& pose,
                                MapHeightLookup map_height = {}) {
    return build(PointSpan(cloud.points), pose, std::move(map_height), cloud.layout);
  }

  /// The same, reading test (c)'s heights from a storage with this builder's geometry.
  template <map::ElevationStorage Storage>
  const MeasurementBatch& build(PointSpan cloud, const Pose& pose, const Storage& storage,
                                ScanLayout layout = {}) {
    if (!(storage.geometry() == geometry_)) {
      throw std::invalid_argument(
          "HeightMeasurementBuilder: the map's resolution differs from the builder's");
    }
    const auto lookup = [&storage](map::CellIndex c) -> std::optional<float> {
      if (auto cell = storage.find(c)) return cell->height;
      return std::nullopt;
    };
    return build(cloud, pose, MapHeightLookup(lookup), layout);
  }
  template <map::ElevationStorage Storage>
  const MeasurementBatch& build(const PointCloud& cloud, const Pose& pose, const Storage& storage) {
    return build(PointSpan(cloud.points), pose, storage, cloud.layout);
  }

  const map::MapGeometry& geometry() const { return geometry_; }
  const NoiseModel& noise() const { return noise_; }
  const SurfaceFilterConfig& filter() const { return filter_; }

 private:
  /// A point that survived the per-point tests, binned. 24 bytes.
  struct BinnedPoint {
    map::CellIndex cell;
    double z;            ///< map frame
    float range_sq;      ///< squared range in the sensor frame, for the variance
    std::uint32_t slot;  ///< index into cells_ (dense path)
  };
  /// A point of the one-pass path waiting in a batch for its cell. 32 bytes.
  struct PendingPoint {
    std::int64_t offset;  ///< into slot_
    double z;             ///< map frame
    float range_sq;       ///< squared range in the sensor frame
    map::CellIndex cell;
  };
  static constexpr std::size_t kBatch = 256;
  /// A point of the one-pass path as its cell took it, recorded for the cells that (b) makes take
  /// their points again. 16 bytes.
  struct TakenPoint {
    std::uint32_t slot;  ///< into cells_
    float range_sq;      ///< squared range in the sensor frame
    double z;            ///< map frame
  };
  /// One touched cell while its points are examined.
  struct CellScratch {
    map::CellIndex index;
    std::int64_t offset = 0;   ///< into slot_ (dense path)
    double floor_z = 0.0;      ///< lowest point of the cell in this cloud
    double floor_limit = 0.0;  ///< (b): floor_z + cell gap
    double map_limit = 0.0;    ///< (c): map height + map gap, or +inf
    /// The measurement so far; -inf: none yet.
    double best_z = -std::numeric_limits<double>::infinity();
    float best_range_sq = std::numeric_limits<float>::infinity();
    /// One-pass path: the highest point, how many points (c) dropped, and whether (b) makes the
    /// cell take its points again.
    bool again = false;
    double max_z = 0.0;
    std::size_t above_map = 0;
  };

  /// What the per-point tests make of a point, the first test it fails.
  enum class PointVerdict : std::int32_t { kPass, kOutOfRange, kAboveClearance, kOutsideMap };
  /// The per-point tests' parameters for one cloud: the pose's rotation (row-major) and
  /// translation, the squared range limits and the clearance height.
  struct PointTests {
    double r[9];
    double t[3];
    double min_range_sq;
    double max_range_sq;
    double clearance_z;
  };
  static constexpr std::size_t kPointBatch = 256;
  /// The per-point tests over points[0, n), n <= kPointBatch, in loops without branches (so they
  /// vectorise): verdict_[k] for every point; cell_i_, cell_j_, z_ and range_sq_ for those that
  /// pass. The same operations, in the same order, as the one-point-at-a-time definition above
  /// test_point_batch (cloud_to_measurements.cc), so the same bits.
  void test_points(const Eigen::Vector3f* points, std::size_t n, const PointTests& tests);
  /// Test (d) over the cloud before the binning: over_free_space_[k] = 1 for every point it
  /// drops. For a cloud that is not organised, or one whose firings are too long for the lanes.
  void mark_over_free_space(PointSpan cloud, ScanLayout layout);
  /// The lanes' rows at least `rows` long.
  void resize_lanes(std::size_t rows);
  /// Calls f(i, j, z, range_sq) for every point (in cell (i, j)) that passes the per-point tests,
  /// counting the others in batch_.stats when `count` is set.
  template <class F>
  void for_each_point(PointSpan cloud, const Pose& pose, bool count, F&& f);
  /// for_each_point's first pass over an organised scan with test (d): kLanes firings at a time,
  /// beam by beam, the per-point tests and test (d) over the same coordinates; over_free_space_
  /// keeps the verdicts for later passes.
  template <class F>
  void for_each_point_in_lanes(PointSpan cloud, const PointTests& tests, bool count, F&& f);
  /// What for_each_point does with point `k` of the cloud, whose per-point tests are at `q` in
  /// verdict_, cell_i_, cell_j_, z_ and range_sq_.
  template <class F>
  void take_point(PointSpan cloud, std::size_t k, std::size_t q, bool count, F& f);
  bool measure_around_sensor(PointSpan cloud, const Pose& pose, const MapHeightLookup& map_height);
  void bin_points(PointSpan cloud, const Pose& pose);
  bool measure_streaming(PointSpan cloud, const Pose& pose, const MapHeightLookup& map_height);
  std::uint32_t dense_cell(std::int32_t i, std::int32_t j, std::int64_t offset, double z);
  void emit_dense(std::int64_t row0, std::int64_t rows, std::int64_t col0, std::int64_t cols,
                  std::int64_t stride);
  /// Test (c)'s limit for the cell: the map's height + the map gap, or +inf.
  double map_limit(map::CellIndex cell, const MapHeightLookup& map_height) const;
  void set_limits(CellScratch& cell, const MapHeightLookup& map_height) const;
  void offer(CellScratch& cell, const BinnedPoint& p);
  /// Makes the point the cell's measurement if it is higher than the best so far.
  static void take_if_best(CellScratch& cell, double z, float range_sq);
  void emit(const CellScratch& cell);
  void measure_dense(const MapHeightLookup& map_height);
  void measure_sorted(const MapHeightLookup& map_height);

  map::MapGeometry geometry_;
  NoiseModel noise_;
  SurfaceFilterConfig filter_;
  double cell_gap_m_;
  double map_gap_m_;
  std::int64_t max_scratch_cells_;
  std::size_t streaming_points_;

  /// Bounding box of the binned cells, inclusive, in 64 bits (a cell at INT32_MAX has no
  /// exclusive end in 32).
  std::int64_t min_i_ = 0, max_i_ = 0, min_j_ = 0, max_j_ = 0;

  /// test_points' output, kPointBatch entries each.
  std::vector<std::int32_t> verdict_;  ///< a PointVerdict each
  std::vector<std::int32_t> cell_i_;
  std::vector<std::int32_t> cell_j_;
  std::vector<double> z_;
  std::vector<float> range_sq_;
  std::vector<float> x_, y_, pz_;  ///< the batch's sensor-frame coordinates

  /// Test (d) in lanes (see kLanes in cloud_to_measurements.cc): the scan's layout, whether the
  /// next pass is the one that takes the test (for_each_point_in_lanes), the squared ranges that
  /// make a ray and a candidate, and the rows of the lanes: flags, reach, slope, running maximum
  /// of reach, bounds, verdicts and the candidates wanted.
  ScanLayout layout_;
  bool lanes_pending_ = false;
  double ray_min_sq_ = 0.0;
  double ray_max_sq_ = 0.0;
  std::vector<std::int32_t> lane_flags_;
  std::vector<float> lane_reach_;
  std::vector<float> lane_slope_;
  std::vector<float> lane_running_;
  std::vector<float> lane_bound_;
  std::vector<std::int32_t> lane_over_;
  std::vector<std::int32_t> lane_tested_;
  /// Test (d) (mark_over_free_space): per point its flags, column, reach and slope; the rays in
  /// column order with the counting sort's offsets; the verdict per point.
  std::vector<std::int32_t> ray_flags_;
  std::vector<std::int32_t> ray_column_;
  std::vector<float> ray_reach_;
  std::vector<float> ray_slope_;
  std::vector<std::uint32_t> column_start_;
  std::vector<std::uint32_t> column_cursor_;
  std::vector<float> sorted_reach_;
  std::vector<float> sorted_slope_;
  std::vector<std::uint32_t> sorted_point_;  ///< point index | 0x80000000 for a candidate
  std::vector<float> column_bound_;  ///< free_space_columns' scratch, the widest column's size
  std::vector<float> column_least_;
  std::vector<std::uint32_t> column_hopeful_;
  std::vector<std::uint8_t> over_free_space_;

  std::vector<BinnedPoint> binned_;
  std::vector<PendingPoint> pending_;  ///< kBatch entries
  /// measure_around_sensor's record of the points taken, kept while the clouds need it: when the
  /// last one had cells that took their points again.
  std::vector<TakenPoint> taken_;
  bool record_taken_ = false;
  std::vector<CellScratch> cells_;
  std::vector<std::int32_t> slot_;  ///< dense scratch grid over the bounding box; -1 = untouched
  MeasurementBatch batch_;
};

}  // namespace burrow::sensor
