#pragma once

// `burrow bench terrain`: the per-scan terrain processes on every storage, through the storage's
// view of the robot window (the cache where there is one), at positions along the tunnels of the
// standard scene. The paper's Table 1 without and with the cache, plus the grid and TiledTree.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "burrow/sim/tunnel_scene.h"
#include "burrow/terrain/config.h"

namespace burrow::bench {

struct TerrainBenchConfig {
  sim::TunnelSceneConfig scene;
  std::vector<double> window_half_extents_m = {10.0, 12.0};  // 20 m, and the default robot window
  double spacing_m = 10.0;
  int positions = 60;
  terrain::TerrainConfig terrain;
  std::vector<std::string> storages = {"grid", "quadtree", "cached_quadtree", "tiled"};
  // The processes run this many times at each position and the fastest time of each is kept:
  // other jobs on the machine only ever add time, so the minimum is the stable figure.
  int repeats = 1;
};

// Mean milliseconds per scan of each step.
struct TerrainStepMeans {
  double cache_update = 0.0;
  double traversability = 0.0;
  double growing = 0.0;
  double cost_map = 0.0;
  double frontiers = 0.0;      // detection + clustering
  double goal_astar = 0.0;     // one A* per representative (the paper's)
  double goal_dijkstra = 0.0;  // one Dijkstra for all
  double total() const {
    return cache_update + traversability + growing + cost_map + frontiers;  // the paper's total
  }
};

struct TerrainBenchRow {
  std::string storage;
  double window_side_m = 0.0;
  std::int64_t window_cells = 0;
  TerrainStepMeans mean;
  std::uint64_t result_digest = 0;  // layers and clusters, to check storages agree
  std::size_t frontier_cells = 0;   // summed over positions
  std::size_t clusters = 0;
  bool goals_agree = true;  // both goal-selection methods chose the same goals
};

struct TerrainBenchReport {
  TerrainBenchConfig config;
  std::size_t scene_cells = 0;
  std::vector<TerrainBenchRow> rows;
};

TerrainBenchReport run_terrain_benchmark(
    const TerrainBenchConfig& config, const std::function<void(const std::string&)>& progress = {});
nlohmann::json to_json(const TerrainBenchReport& report);
std::string to_markdown(const TerrainBenchReport& report);

}  // namespace burrow::bench
