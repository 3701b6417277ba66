#include "burrow/robot/explorer_config.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <variant>

#include "burrow/robot/sensor_models.h"

namespace burrow::robot {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The widest strip of unknown cells the explorer's planning bridges (TerrainConfig).
constexpr double kBridgeGapM = 0.45;

}  // namespace

double window_half_extent(double sensor_max_range_m) {
  return std::min(sensor_max_range_m, 10.0) + 2.0;
}

double blind_radius(const RobotProfile& p) {
  // The lowest ray of a camera or the lowest beam of a lidar, degrees below the horizon.
  const double down_deg =
      p.sensor_pitch_deg +
      std::visit([](const auto& s) { return s.vertical_fov_deg / 2.0; }, p.sensor);
  if (down_deg <= 1.0) return 10.0;
  return p.sensor_height_m / std::tan(std::min(down_deg, 89.0) * kDeg) +
         std::abs(p.sensor_forward_m);
}

explore::ExplorerConfig explorer_config(const RobotProfile& p, const ExplorerOptions& o) {
  if (!(o.resolution > 0.0) || !std::isfinite(o.resolution)) {
    throw std::invalid_argument("resolution must be a positive number of metres");
  }
  if (o.window_half_extent_m &&
      (!(*o.window_half_extent_m > 0.0) || !std::isfinite(*o.window_half_extent_m))) {
    throw std::invalid_argument("window half extent must be a positive number of metres");
  }
  explore::ExplorerConfig e;
  e.terrain.resolution = o.resolution;
  e.terrain.g_max = o.g_max.value_or(p.g_max_m);
  e.terrain.robot_radius = o.robot_radius.value_or(p.radius_m);
  // The strip at the foot of a step down that the sensor cannot see from above: 3-5 cells at
  // 7.5 cm below 0.08-0.14 m steps, seen from the wheeled robot's lidar. Up to 0.45 m of it is
  // bridged, and steps up to 2.5 g_max high (the map's heights around a step are a few
  // centimetres off, so its rise there can exceed the truth's).
  e.terrain.bridge_max_gap_cells =
      std::max(1, static_cast<int>(std::floor(kBridgeGapM / o.resolution + 1e-6)));
  e.terrain.bridge_max_rise = 2.5 * e.terrain.g_max;
  e.noise = o.noise.value_or(mapping_noise_model(p));
  if (const auto why = e.noise.validation_error()) throw std::invalid_argument(*why);
  e.window.half_extent_m =
      o.window_half_extent_m.value_or(window_half_extent(e.noise.max_range_m()));
  e.surface_filter.sensor_height_m = o.sensor_height_m.value_or(p.sensor_height_m);
  e.surface_filter.clearance_m = o.clearance_m.value_or(p.clearance_m);
  e.surface_filter.free_space_below = free_space_test(p.sensor);
  e.fusion.conflict_sigmas = o.fusion_conflict_sigmas;
  e.follower.max_speed_mps = p.max_speed_mps;
  e.follower.max_angular_radps = p.max_angular_radps;
  e.follower.control_period_s = o.control_period_s;
  // Room to brake from full speed at the acceleration limit, so the 1 cm tolerance holds.
  e.follower.slow_down_distance_m =
      std::max(e.follower.slow_down_distance_m,
               1.2 * p.max_speed_mps * p.max_speed_mps / (2.0 * p.max_accel_mps2));
  e.follower.pass_radius_m = o.waypoint_pass_radius_m.value_or(
      std::max(2.0 * o.resolution, 2.0 * p.max_speed_mps * o.control_period_s));
  e.follower.max_angular_accel_radps2 = p.max_angular_accel_radps2;
  // Waypoints where the path really bends: an 8-connected A* path is a staircase of one-cell
  // steps, and keeping every step (a tolerance below half a cell) makes a 45 degree stop of each.
  // Two cells still keep the path within a cell of what the planner found.
  e.path_simplify_tolerance_m = std::max(e.path_simplify_tolerance_m, 2.0 * o.resolution);
  e.memory.enabled = o.global_memory;
  e.strategy = o.strategy;
  if (o.tour_close_looks) e.tour.close_after_looks = *o.tour_close_looks;
  if (o.early_decision_m) e.early_decision_m = *o.early_decision_m;
  if (smooth_paths_of(o)) {
    // Corners cut by up to 0.5 m: a 90 degree corner of the paths through a mine's drifts is
    // then driven as a curve of about 0.7 m radius instead of a stop and a turn on the spot.
    e.corner_cut_m = 0.5;
  }
  if (o.follower_lookahead_m) e.follower.lookahead_m = *o.follower_lookahead_m;
  if (o.two_way) {
    if (!std::holds_alternative<LidarSpec>(p.sensor)) {  // a lidar sees all around
      throw std::invalid_argument("two_way: the " + p.name +
                                  " robot's sensor looks ahead only; driving in reverse it would "
                                  "map nothing along its path");
    }
    e.follower.two_way = true;
  }
  e.tour.price_turns = o.tour_price_turns;
  // Frontier closing (tour): looks count from beyond the disc the sensor never sees, over the
  // next 3 m, within the sensor's horizontal field of view.
  e.tour.min_range_m = blind_radius(p) + 0.5;
  e.tour.max_range_m = e.tour.min_range_m + 3.0;
  e.tour.field_of_view_rad = std::visit(
      [&](const auto& s) {
        if constexpr (requires { s.horizontal_fov_deg; }) {
          return s.horizontal_fov_deg * kDeg;
        } else {
          return 2.0 * std::numbers::pi;
        }
      },
      p.sensor);
  if (o.approach_radius_m) e.approach_radius_m = *o.approach_radius_m;
  if (o.approach_wide_radius_m) e.approach_wide_radius_m = *o.approach_wide_radius_m;
  if (o.frontier_min_cells) e.terrain.frontier_min_cells = *o.frontier_min_cells;
  if (o.travel_min_cells) e.memory.travel_min_cells = *o.travel_min_cells;
  // The sensor does not see the floor right around the robot (a level lidar's lowest beam meets
  // it metres away); planning starts from the nearest known cell beyond that blind disc.
  e.start_search_radius_m = std::max(e.start_search_radius_m, blind_radius(p) + 0.5);
  explore::validate(e);
  return e;
}

mapping::MapperConfig mapper_config(const RobotProfile& profile, const ExplorerOptions& options,
                                    map::StorageKind storage) {
  mapping::MapperConfig m = explore::mapper_config(explorer_config(profile, options));
  m.storage = storage;
  return m;
}

}  // namespace burrow::robot
