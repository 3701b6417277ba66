// `burrow plan`: A* between two cells of a user's elevation grid (.npy), printed as JSON
// (issue 3's CLI contract).
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "burrow/io/npy.h"
#include "burrow/terrain/height_grid.h"
#include "burrow/terrain/obstacles.h"
#include "burrow/terrain/planner.h"
#include "burrow/terrain/traversability.h"
#include "commands.h"
#include "elevation_input.h"

namespace burrow::cli {
namespace {

struct PlanOptions {
  std::string elevation;
  std::string from;
  std::string to;
  terrain::TerrainConfig config;
};

// "I,J" -> cell (I, J).
map::CellIndex parse_cell(const std::string& text, const char* what) {
  const auto comma = text.find(',');
  map::CellIndex c;
  auto parse = [&](const char* b, const char* e, std::int32_t& v) {
    while (b < e && *b == ' ') ++b;
    const auto [p, err] = std::from_chars(b, e, v);
    return err == std::errc{} && p == e;
  };
  const char* s = text.data();
  if (comma == std::string::npos || !parse(s, s + comma, c.i) ||
      !parse(s + comma + 1, s + text.size(), c.j)) {
    throw UserError(std::string("--") + what + " must be I,J (two integers), got '" + text + "'");
  }
  return c;
}

// The end of a path must be a cell of the grid the robot can stand on.
void require_node(const terrain::TerrainLayers& layers, map::CellIndex c, const char* what) {
  const std::string name =
      std::string(what) + " (" + std::to_string(c.i) + ", " + std::to_string(c.j) + ")";
  if (!layers.contains(c)) {
    throw UserError(name + " is outside the grid of " + std::to_string(layers.rows()) + " x " +
                    std::to_string(layers.cols()) + " cells");
  }
  switch (layers.grown[layers.offset(c)]) {
    case terrain::kUnknown:
      throw UserError(name + " is unknown (NaN in the elevation grid)");
    case terrain::kUntraversable:
      throw UserError(name + " is not traversable" +
                      (layers.traversable[layers.offset(c)] == terrain::kUntraversable
                           ? std::string(" (height step above --gmax)")
                           : std::string(" (within --robot-radius of an untraversable cell)")));
    default:
      break;
  }
}

void run_plan(const PlanOptions& o) {
  const terrain::TerrainConfig& config = o.config;
  terrain::validate(config);  // std::invalid_argument: exit code 2
  const map::CellIndex from = parse_cell(o.from, "from");
  const map::CellIndex to = parse_cell(o.to, "to");
  const io::Grid2D input = read_elevation(o.elevation);
  const map::DenseGrid grid =
      terrain::dense_grid_from_heights(input.values, input.rows, input.cols, config.resolution);
  const auto view = grid.view(terrain::grid_box(input.rows, input.cols));

  terrain::TerrainLayers layers;
  terrain::assess_traversability(view, config, layers);
  terrain::grow_obstacles(view, config, layers);
  terrain::build_cost_map(view, config, layers);
  require_node(layers, from, "start");
  require_node(layers, to, "goal");

  const terrain::PathResult p = terrain::plan_path(layers, from, to, config);
  nlohmann::json path = nlohmann::json::array();
  for (const auto& c : p.path) path.push_back({c.i, c.j});
  nlohmann::json out;
  out["found"] = p.found;
  out["cost"] = p.found ? nlohmann::json(p.cost) : nlohmann::json(nullptr);
  out["length_m"] = p.length_m;
  out["expansions"] = p.expansions;
  out["path"] = std::move(path);
  std::cout << out.dump() << std::endl;
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  auto* cmd = app.add_subcommand(
      "plan", "A* path between two cells of an elevation grid (.npy, NaN = unknown), as JSON");
  cmd->add_option("--elevation", o->elevation,
                  "2-D float32/float64 .npy heights in metres; [i][j] is cell (i, j)")
      ->required();
  cmd->add_option("--resolution", o->config.resolution, "Cell size, metres")->required();
  cmd->add_option("--from", o->from, "Start cell I,J")->required();
  cmd->add_option("--to", o->to, "Goal cell I,J")->required();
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
  cmd->add_option("--max-expansions", o->config.max_expansions,
                  "A* expansion budget; 0 = unlimited")
      ->capture_default_str();
  cmd->callback([o] { run_plan(*o); });
}

}  // namespace burrow::cli
