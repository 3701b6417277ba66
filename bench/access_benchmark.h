#pragma once

// `burrow bench access`: builds the standard synthetic tunnel scene in every storage and measures
// memory, insertion, random reads and the window stencil, in one run so the ratios are fair.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "burrow/sim/tunnel_scene.h"

namespace burrow::bench {

struct AccessBenchConfig {
  sim::TunnelSceneConfig scene;
  double window_half_extent_m = 10.0;  // a 20 m x 20 m window
  double window_spacing_m = 5.0;       // window positions along the tunnels
  int window_positions = 200;
  std::size_t random_reads = 1'000'000;
  std::size_t insert_batch = 20'000;  // cells per fuse_all call, like one cloud's worth
  int repeats = 3;                    // each timing is the best of this many runs
  // Any of grid, quadtree, cached_quadtree, tiled, tiled_quantised.
  std::vector<std::string> storages = {"grid", "quadtree", "cached_quadtree", "tiled"};
};

struct StorageAccessResult {
  std::string storage;
  std::size_t known_cells = 0;
  std::size_t memory_bytes = 0;
  double bytes_per_known_cell = 0.0;
  double insert_ns_per_cell = 0.0;
  double random_read_ns = 0.0;
  double window_update_ns_per_cell = 0.0;
  double window_stencil_ns_per_cell = 0.0;
  std::uint64_t checksum = 0;
  std::uint64_t stencil_checksum = 0;
};

struct AccessBenchReport {
  AccessBenchConfig config;
  std::size_t scene_cells = 0;
  double scene_centreline_m = 0.0;
  std::int64_t window_cells = 0;  // cells per window evaluated by the stencil
  std::vector<StorageAccessResult> results;
};

using Progress = std::function<void(const std::string&)>;

// Throws std::invalid_argument for an unknown storage name.
AccessBenchReport run_access_benchmark(const AccessBenchConfig& config,
                                       const Progress& progress = {});

nlohmann::json to_json(const AccessBenchReport& report);
// A Markdown table with ratios against the grid and the targets checked.
std::string to_markdown(const AccessBenchReport& report);

}  // namespace burrow::bench
