#pragma once

// The one derivation of the explorer's (and so the mapper's) configuration from a robot profile
// and what a user chose on top of it. A mission, `burrow map`, the ROS node and a replay all
// call it, so the same clouds give the same map whichever entry point maps them.

#include <optional>

#include "burrow/explore/config.h"
#include "burrow/map/fusion_defaults.h"
#include "burrow/map/geometry.h"
#include "burrow/mapping/elevation_mapper.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sensor/noise_model.h"

namespace burrow::robot {

/// What a user sets on top of the robot profile. Every unset optional takes the profile's value
/// or the rule named beside it.
struct ExplorerOptions {
  double resolution = map::kDefaultResolution;
  std::optional<double> g_max;         ///< default: the profile's
  std::optional<double> robot_radius;  ///< default: the profile's
  /// Default: the robot's mapping_noise_model.
  std::optional<sensor::NoiseModel> noise;
  /// Default: window_half_extent(noise's maximum range).
  std::optional<double> window_half_extent_m;
  std::optional<double> sensor_height_m;  ///< above the ground contact; default: the profile's
  std::optional<double> clearance_m;      ///< ceiling filter; default: the profile's
  /// The map fusion's conflict rule (map::FusionConfig::conflict_sigmas); 0: the paper's update.
  double fusion_conflict_sigmas = map::kDefaultConflictSigmas;
  double control_period_s = 0.05;
  /// Waypoints passed at speed, or overshot, count as reached within this distance
  /// (control::FollowerConfig::pass_radius_m); 0 is the paper's 1 cm rule alone. Default: two
  /// map cells, or two control periods at top speed if that is more.
  std::optional<double> waypoint_pass_radius_m;
  bool global_memory = true;  ///< false: the paper's local-only explorer (strategy kPaper)
  /// How the explorer chooses its goals (explore::Strategy): the tour, which covers the target
  /// worlds' loops in less time and ends soon after the ground is covered
  /// (docs/exploration-strategies.md). Without the global memory only the paper's rule can run;
  /// the front ends choose it then unless a strategy is given (default_strategy).
  explore::Strategy strategy = explore::Strategy::kTour;
  /// Paths driven at speed: corners rounded (ExplorerConfig::corner_cut_m), so that the follower
  /// passes them instead of stopping to turn on the spot. Default: on for the nearest and tour
  /// strategies, off for the paper's (its missions as they were).
  std::optional<bool> smooth_paths;
  /// control::FollowerConfig::lookahead_m: pure pursuit between stops (0.6 s at top speed, 0.6 m
  /// for the wheeled robot, drives its rounded corners at about 0.7 m/s). Default: 0, the
  /// paper's waypoint law.
  std::optional<double> follower_lookahead_m;
  /// control::FollowerConfig::two_way: stretches of path driven in reverse where that saves a
  /// turn on the spot. Only for a robot whose sensor sees all around (a lidar's 360 degrees):
  /// explorer_config throws for a camera.
  bool two_way = false;
  /// Tour: the first leg priced with the turn before it (explore::TourConfig::price_turns).
  bool tour_price_turns = false;
  /// Tour: looks that close a frontier (explore::TourConfig::close_after_looks; 0: never
  /// closed). Default: the explorer's.
  std::optional<int> tour_close_looks;
  /// Nearest and tour: path left to a local goal, its frontier resolved, at which the next goal
  /// is chosen (ExplorerConfig::early_decision_m; 0: at the goal). Default: the explorer's.
  std::optional<double> early_decision_m;
  /// How far from an unreachable representative an approach may end (ExplorerConfig::
  /// approach_radius_m). Default: the explorer's.
  std::optional<double> approach_radius_m;
  /// A representative that no cell within that radius serves is approached from cells within
  /// this one (ExplorerConfig::approach_wide_radius_m; 0: none). Default: the explorer's.
  std::optional<double> approach_wide_radius_m;
  /// Frontier groups of fewer cells are no goals (terrain::TerrainConfig::frontier_min_cells).
  /// Default: the explorer's.
  std::optional<int> frontier_min_cells;
  /// Remembered frontiers of fewer cells are not travelled to (explore::GlobalMemoryConfig::
  /// travel_min_cells). Default: the explorer's.
  std::optional<int> travel_min_cells;
};

/// The strategy a front end (CLI, ROS node, Python) uses when none is given: the tour, or the
/// paper's rule without the global memory (the other strategies need it).
inline explore::Strategy default_strategy(bool global_memory) {
  return global_memory ? explore::Strategy::kTour : explore::Strategy::kPaper;
}

/// Whether paths are smoothed for these options (ExplorerOptions::smooth_paths, else its default).
inline bool smooth_paths_of(const ExplorerOptions& options) {
  return options.smooth_paths.value_or(options.strategy != explore::Strategy::kPaper);
}

/// The window's half extent for a sensor that sees this far: what it sees plus a 2 m margin,
/// capped at 10 m of range (a 30 m lidar's full range would make every scan's processes 9 times
/// the work for cells seen at grazing angles).
double window_half_extent(double sensor_max_range_m);

/// Radius around the robot's centre inside which the profile's sensor never sees the floor (the
/// lowest ray of a camera, the lowest beam of a lidar).
double blind_radius(const RobotProfile& profile);

/// The explorer configuration for this robot and these options: terrain limits, the window, the
/// noise model, the surface filter (with the lidar's free-space test), the follower's limits,
/// frontier closing and the strategy. Throws std::invalid_argument naming the value for options
/// out of range (explore::validate).
explore::ExplorerConfig explorer_config(const RobotProfile& profile,
                                        const ExplorerOptions& options = {});

/// The mapping half of it (explore::mapper_config of explorer_config), with this storage.
mapping::MapperConfig mapper_config(const RobotProfile& profile,
                                    const ExplorerOptions& options = {},
                                    map::StorageKind storage = map::StorageKind::kTiled);

}  // namespace burrow::robot
