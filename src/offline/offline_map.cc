#include "burrow/offline/offline_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "burrow/explore/explorer.h"
#include "burrow/explore/replay.h"
#include "burrow/io/npy.h"
#include "burrow/report/outputs.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"

namespace burrow::offline {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

nlohmann::json build_map(sensor::CloudSource& source, const MapConfig& config,
                         const std::filesystem::path& out_dir,
                         std::optional<std::size_t> frames_total,
                         const ProgressCallback& progress) {
  const auto wall_start = Clock::now();
  const robot::RobotProfile profile = robot::robot_profile(config.robot);
  const explore::ExplorerConfig ecfg = robot::explorer_config(profile, config.options);
  std::filesystem::create_directories(out_dir);

  explore::Explorer explorer(ecfg, config.storage);
  std::size_t read = 0, skipped = 0, points = 0;
  sensor::MeasurementStats totals;
  nlohmann::json skipped_frames = nlohmann::json::array();
  explore::Stats read_ms;
  report::MapPictureOverlay overlay;
  sensor::StampedCloud frame;
  for (std::size_t index = 0;; ++index) {
    const auto t0 = Clock::now();
    try {
      if (!source.next(frame)) break;
    } catch (const io::FormatError& e) {
      if (!config.skip_bad_frames) throw;
      ++skipped;
      // The messages of the first frames tell what is wrong; a thousand more would not.
      if (skipped_frames.size() < 100) {
        skipped_frames.push_back({{"frame", index}, {"error", e.what()}});
      }
      continue;
    }
    read_ms.add(ms_since(t0));
    ++read;
    points += frame.points.size();
    explore::integrate_recorded(explorer, frame);  // the ROS node's step, too
    const sensor::MeasurementStats& s = explorer.last_measurement_stats();
    totals.points_in += s.points_in;
    totals.non_finite += s.non_finite;
    totals.out_of_range += s.out_of_range;
    totals.above_clearance += s.above_clearance;
    totals.outside_map += s.outside_map;
    totals.over_free_space += s.over_free_space;
    totals.above_cell_floor += s.above_cell_floor;
    totals.above_map_surface += s.above_map_surface;
    totals.points_used += s.points_used;
    totals.cells_measured += s.cells_measured;
    overlay.trajectory.push_back(
        {frame.sensor_pose.translation().x(), frame.sensor_pose.translation().y()});
    if (progress) {
      progress({read + skipped, frames_total, points, explorer.map().known_cells()});
    }
  }

  const auto& storage = explorer.map();
  for (const auto& f : explorer.memory().frontiers()) overlay.frontiers.push_back(f.position);
  report::write_map_outputs(storage, out_dir, overlay);

  nlohmann::json rep;
  rep["source"] = source.describe();
  rep["robot"] = profile.name;
  rep["storage"] = std::string(map::storage_name(config.storage));
  rep["resolution_m"] = config.options.resolution;
  rep["noise"] = std::string(ecfg.noise.name());
  rep["fusion"] = {{"conflict_sigmas", ecfg.fusion.conflict_sigmas},
                   {"conflicts", explorer.fusion_conflicts()}};
  rep["clouds_read"] = read;
  rep["clouds_skipped"] = skipped;
  rep["skipped"] = skipped_frames;
  rep["points"] = {{"read", points},
                   {"non_finite", totals.non_finite},
                   {"out_of_range", totals.out_of_range},
                   {"above_clearance", totals.above_clearance},
                   {"outside_map", totals.outside_map},
                   {"over_free_space", totals.over_free_space},
                   {"above_cell_floor", totals.above_cell_floor},
                   {"above_map_surface", totals.above_map_surface},
                   {"used", totals.points_used},
                   {"cell_measurements", totals.cells_measured}};
  rep["map"] = report::map_summary_json(storage);
  rep["known_area_m2"] = static_cast<double>(storage.known_cells()) * config.options.resolution *
                         config.options.resolution;
  if (const auto box = storage.known_bounds()) {
    rep["bounds_cells"] = {box->min.i, box->min.j, box->max.i, box->max.j};
  }
  nlohmann::json steps = report::step_timings_json(explorer.timings());
  steps["read"] = {{"mean_ms", read_ms.mean()},
                   {"p95_ms", read_ms.p95()},
                   {"max_ms", read_ms.max()},
                   {"count", read_ms.count()}};
  rep["steps"] = steps;
  rep["remembered_frontiers"] = explorer.memory().frontiers().size();
  rep["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall_start).count();
  report::write_report(out_dir, rep);
  return rep;
}

}  // namespace burrow::offline
