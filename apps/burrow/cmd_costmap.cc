// `burrow costmap`: the terrain layers of a user's elevation grid (.npy), written as .npy files
// plus the frontier clusters as JSON (issue 3's CLI contract).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "burrow/io/npy.h"
#include "burrow/terrain/height_grid.h"
#include "burrow/terrain/pipeline.h"
#include "commands.h"
#include "elevation_input.h"

namespace burrow::cli {
namespace {

struct CostmapOptions {
  std::string elevation;
  std::string out;
  terrain::TerrainConfig config;
};

void write_layers(const std::filesystem::path& dir, const terrain::TerrainLayers& layers) {
  const auto rows = static_cast<std::size_t>(layers.rows());
  const auto cols = static_cast<std::size_t>(layers.cols());
  io::write_npy(dir / "traversable.npy", layers.traversable.data(), rows, cols);
  io::write_npy(dir / "grown.npy", layers.grown.data(), rows, cols);
  io::write_npy(dir / "distance.npy", layers.distance.data(), rows, cols);
  io::write_npy(dir / "cost.npy", layers.cost.data(), rows, cols);
  io::write_npy(dir / "frontiers.npy", layers.frontier.data(), rows, cols);
}

nlohmann::json clusters_json(const std::vector<terrain::FrontierCluster>& clusters) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : clusters) {
    nlohmann::json cells = nlohmann::json::array();
    for (const auto& x : c.cells) cells.push_back({x.i, x.j});
    list.push_back({{"id", c.id},
                    {"size", c.cells.size()},
                    {"representative", {c.representative.i, c.representative.j}},
                    {"cells", std::move(cells)}});
  }
  return list;
}

void run_costmap(const CostmapOptions& o) {
  terrain::TerrainConfig config = o.config;
  terrain::validate(config);  // std::invalid_argument: exit code 2
  const io::Grid2D input = read_elevation(o.elevation);
  const map::DenseGrid grid =
      terrain::dense_grid_from_heights(input.values, input.rows, input.cols, config.resolution);
  const map::CellBox box = terrain::grid_box(input.rows, input.cols);

  terrain::TerrainPipeline pipeline(config);
  pipeline.run(grid.view(box));
  const terrain::TerrainLayers& layers = pipeline.layers();

  const std::filesystem::path dir(o.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw UserError("cannot create output directory " + o.out + ": " + ec.message());
  }
  write_layers(dir, layers);
  {
    std::ofstream f(dir / "clusters.json");
    f << clusters_json(pipeline.clusters()).dump() << "\n";
    if (!f) throw std::runtime_error("cannot write " + (dir / "clusters.json").string());
  }

  std::size_t untraversable = 0, grown = 0, frontier = 0;
  for (std::size_t k = 0; k < layers.cells(); ++k) {
    untraversable += layers.traversable[k] == terrain::kUntraversable;
    grown += layers.grown[k] == terrain::kUntraversable;
    frontier += layers.frontier[k];
  }
  std::cout << "costmap: " << input.rows << " x " << input.cols << " cells, " << grid.known_cells()
            << " known, " << untraversable << " untraversable, " << grown
            << " untraversable after growing, " << frontier << " frontier cells in "
            << pipeline.clusters().size() << " clusters; wrote " << dir.string() << std::endl;
}

}  // namespace

void add_costmap_command(CLI::App& app) {
  auto o = std::make_shared<CostmapOptions>();
  auto* cmd = app.add_subcommand(
      "costmap",
      "Traversability, grown obstacles, distance, cost map, frontiers and frontier clusters of "
      "an elevation grid (.npy, NaN = unknown)");
  cmd->add_option("--elevation", o->elevation,
                  "2-D float32/float64 .npy heights in metres; [i][j] is cell (i, j)")
      ->required();
  cmd->add_option("--resolution", o->config.resolution, "Cell size, metres")->required();
  cmd->add_option("--gmax", o->config.g_max,
                  "Largest height difference to a 4-neighbour a traversable cell may have, m")
      ->capture_default_str();
  cmd->add_option("--robot-radius", o->config.robot_radius,
                  "Radius untraversable cells are grown by, m")
      ->capture_default_str();
  cmd->add_option("--cost-weight", o->config.cost_weight,
                  "W in d = W max(0, 1 - dist / influence)^2; 0 disables the cost")
      ->capture_default_str();
  cmd->add_option("--influence", o->config.influence_distance,
                  "Distance from an untraversable cell at which the cost reaches 0, m")
      ->capture_default_str();
  cmd->add_option("--cluster-size", o->config.cluster_max_size,
                  "Largest number of cells in a frontier cluster")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory (created if missing)")->required();
  cmd->callback([o] { run_costmap(*o); });
}

}  // namespace burrow::cli
