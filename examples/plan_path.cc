// Loads a saved map, computes its cost map (traversability, growing, distance-transform cost)
// and plans an A* path between two points: burrow's terrain processes as a library.
// Usage: plan_path MAP.burrow X0 Y0 X1 Y1 (metres, in the map frame).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "burrow/io/map_file.h"
#include "burrow/map/elevation_map.h"
#include "burrow/terrain/pipeline.h"

int main(int argc, char** argv) try {
  if (argc != 6) {
    std::fprintf(stderr, "usage: plan_path MAP.burrow X0 Y0 X1 Y1\n");
    return 2;
  }
  const burrow::map::ElevationMap map =
      burrow::io::load_map(argv[1], burrow::map::StorageKind::kTiled);
  const auto box = map.known_bounds();
  if (!box) throw std::runtime_error("the map has no known cell");
  burrow::terrain::TerrainConfig config;  // g_max 0.1 m, robot radius 0.3 m: the paper's robot
  config.resolution = map.geometry().resolution();
  config.max_expansions = 0;  // no budget: the whole map is the horizon
  burrow::terrain::TerrainPipeline pipeline(config);
  map.visit([&](const auto& storage) { pipeline.run(storage.view(*box)); });
  const auto from = map.geometry().index_of(std::atof(argv[2]), std::atof(argv[3]));
  const auto to = map.geometry().index_of(std::atof(argv[4]), std::atof(argv[5]));
  const burrow::terrain::PathResult path =
      burrow::terrain::plan_path(pipeline.layers(), from, to, config);
  if (!path.found) {
    std::printf("no path (%lld cells expanded)\n", static_cast<long long>(path.expansions));
    return 1;
  }
  std::printf("path of %zu cells, %.2f m, cost %.2f, %lld cells expanded\n", path.path.size(),
              path.length_m, path.cost, static_cast<long long>(path.expansions));
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "plan_path: %s\n", e.what());
  return 1;
}
