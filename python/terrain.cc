// burrow.costmap and burrow.plan: the terrain layers and A* of `burrow costmap` and
// `burrow plan` over a numpy elevation grid, the same processes on the same cells
// (docs/python.md; tests/python/test_terrain.py compares them with the CLI's outputs).

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "bindings.h"
#include "burrow/map/dense_grid.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/height_grid.h"
#include "burrow/terrain/pipeline.h"

namespace py = pybind11;

namespace burrow::python {
namespace {

// The options of the terrain processes a call gives, each unset one the default's.
struct TerrainOptions {
  std::optional<double> g_max;
  std::optional<double> robot_radius;
  std::optional<double> cost_weight;
  std::optional<double> influence;
  std::optional<int> cluster_size;
  std::optional<int> frontier_min_cells;
  std::optional<int> max_expansions;
  std::optional<std::string> robot;
};

// The terrain configuration for a grid of this resolution: terrain::TerrainConfig's defaults
// (`burrow costmap`'s and `burrow plan`'s), or with a robot the one its missions run with
// (robot::explorer_config), and the options given on top. Validated: std::invalid_argument
// names a bad value.
terrain::TerrainConfig terrain_config(double resolution, const TerrainOptions& o) {
  terrain::TerrainConfig c;
  if (o.robot) {
    robot::ExplorerOptions e;
    e.resolution = resolution;
    e.g_max = o.g_max;
    e.robot_radius = o.robot_radius;
    c = robot::explorer_config(robot::robot_profile(*o.robot), e).terrain;
  } else {
    c.resolution = resolution;
    if (o.g_max) c.g_max = *o.g_max;
    if (o.robot_radius) c.robot_radius = *o.robot_radius;
  }
  if (o.cost_weight) c.cost_weight = *o.cost_weight;
  if (o.influence) c.influence_distance = *o.influence;
  if (o.cluster_size) c.cluster_max_size = *o.cluster_size;
  if (o.frontier_min_cells) c.frontier_min_cells = *o.frontier_min_cells;
  if (o.max_expansions) c.max_expansions = *o.max_expansions;
  terrain::validate(c);
  return c;
}

// A 2-D float array as the CLI reads a .npy grid: element [i][j] is cell (i, j), NaN unknown.
// `values` keeps the float64 C-order array (the input itself when it is one) alive.
struct HeightGrid {
  py::array_t<double, py::array::c_style | py::array::forcecast> values;
  std::size_t rows = 0;
  std::size_t cols = 0;

  std::span<const double> span() const { return {values.data(), rows * cols}; }
};

HeightGrid height_grid(const py::array& heights) {
  if (heights.ndim() != 2) {
    throw py::value_error("heights must be a 2-D array, got shape " +
                          std::string(py::str(heights.attr("shape"))));
  }
  if (heights.dtype().kind() != 'f') {
    throw py::value_error("heights must be a float array (float32 or float64), got " +
                          std::string(py::str(heights.dtype())));
  }
  HeightGrid g;
  g.values = decltype(g.values)::ensure(heights);
  if (!g.values) throw py::error_already_set();
  g.rows = static_cast<std::size_t>(heights.shape(0));
  g.cols = static_cast<std::size_t>(heights.shape(1));
  return g;
}

template <class T>
py::array_t<T> layer_array(const std::vector<T>& v, const terrain::TerrainLayers& layers) {
  py::array_t<T> out(
      {static_cast<py::ssize_t>(layers.rows()), static_cast<py::ssize_t>(layers.cols())});
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<std::int32_t> cells_array(const std::vector<map::CellIndex>& cells) {
  py::array_t<std::int32_t> out({static_cast<py::ssize_t>(cells.size()), py::ssize_t{2}});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    w(static_cast<py::ssize_t>(k), 0) = cells[k].i;
    w(static_cast<py::ssize_t>(k), 1) = cells[k].j;
  }
  return out;
}

py::dict costmap(const py::array& heights, double resolution, const TerrainOptions& options) {
  const terrain::TerrainConfig config = terrain_config(resolution, options);
  const HeightGrid input = height_grid(heights);
  std::optional<terrain::TerrainPipeline> pipeline;
  {
    py::gil_scoped_release unlocked;
    const map::DenseGrid grid =
        terrain::dense_grid_from_heights(input.span(), input.rows, input.cols, config.resolution);
    pipeline.emplace(config);
    pipeline->run(grid.view(terrain::grid_box(input.rows, input.cols)));
  }
  const terrain::TerrainLayers& layers = pipeline->layers();
  py::list clusters;
  for (const auto& c : pipeline->clusters()) {
    py::dict d;
    d["id"] = c.id;
    d["size"] = c.cells.size();
    d["representative"] = py::make_tuple(c.representative.i, c.representative.j);
    d["cells"] = cells_array(c.cells);
    clusters.append(std::move(d));
  }
  py::dict out;
  out["traversable"] = layer_array(layers.traversable, layers);
  out["grown"] = layer_array(layers.grown, layers);
  out["distance"] = layer_array(layers.distance, layers);
  out["cost"] = layer_array(layers.cost, layers);
  out["frontiers"] = layer_array(layers.frontier, layers);
  out["clusters"] = std::move(clusters);
  return out;
}

// An end of a path must be a cell of the grid the robot can stand on (what `burrow plan` checks,
// with the module's argument names).
void require_node(const terrain::TerrainLayers& layers, std::tuple<std::int64_t, std::int64_t> c,
                  const char* what) {
  const auto [i, j] = c;
  const std::string name =
      std::string(what) + " (" + std::to_string(i) + ", " + std::to_string(j) + ")";
  if (i < 0 || j < 0 || i >= layers.rows() || j >= layers.cols()) {
    throw py::value_error(name + " is outside the grid of " + std::to_string(layers.rows()) +
                          " x " + std::to_string(layers.cols()) + " cells");
  }
  const map::CellIndex cell{static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)};
  switch (layers.grown[layers.offset(cell)]) {
    case terrain::kUnknown:
      throw py::value_error(name + " is unknown (NaN in heights)");
    case terrain::kUntraversable:
      throw py::value_error(name + " is not traversable" +
                            (layers.traversable[layers.offset(cell)] == terrain::kUntraversable
                                 ? std::string(" (height step above g_max)")
                                 : std::string(" (within robot_radius of an untraversable cell)")));
    default:
      break;
  }
}

py::dict plan(const py::array& heights, double resolution,
              std::tuple<std::int64_t, std::int64_t> start,
              std::tuple<std::int64_t, std::int64_t> goal, std::tuple<double, double> origin,
              const TerrainOptions& options) {
  const terrain::TerrainConfig config = terrain_config(resolution, options);
  const HeightGrid input = height_grid(heights);
  terrain::TerrainLayers layers;
  {
    py::gil_scoped_release unlocked;
    const map::DenseGrid grid =
        terrain::dense_grid_from_heights(input.span(), input.rows, input.cols, config.resolution);
    const auto view = grid.view(terrain::grid_box(input.rows, input.cols));
    terrain::assess_traversability(view, config, layers);
    terrain::grow_obstacles(view, config, layers);
    terrain::build_cost_map(view, config, layers);
  }
  require_node(layers, start, "start");
  require_node(layers, goal, "goal");
  const auto cell = [](std::tuple<std::int64_t, std::int64_t> c) {
    return map::CellIndex{static_cast<std::int32_t>(std::get<0>(c)),
                          static_cast<std::int32_t>(std::get<1>(c))};
  };
  terrain::PathResult p;
  {
    py::gil_scoped_release unlocked;
    p = terrain::plan_path(layers, cell(start), cell(goal), config);
  }
  const auto k = static_cast<py::ssize_t>(p.path.size());
  py::array_t<std::int64_t> path({k, py::ssize_t{2}});
  py::array_t<double> path_xy({k, py::ssize_t{2}});
  auto wc = path.mutable_unchecked<2>();
  auto wx = path_xy.mutable_unchecked<2>();
  const auto [x0, y0] = origin;
  for (py::ssize_t n = 0; n < k; ++n) {
    const map::CellIndex c = p.path[static_cast<std::size_t>(n)];
    wc(n, 0) = c.i;
    wc(n, 1) = c.j;
    wx(n, 0) = x0 + (c.i + 0.5) * config.resolution;
    wx(n, 1) = y0 + (c.j + 0.5) * config.resolution;
  }
  py::dict out;
  out["found"] = p.found;
  out["cost"] = p.found ? py::object(py::float_(p.cost)) : py::object(py::none());
  out["length_m"] = p.length_m;
  out["expansions"] = p.expansions;
  out["path"] = std::move(path);
  out["path_xy"] = std::move(path_xy);
  return out;
}

}  // namespace

void bind_terrain(py::module_& m) {
  m.def(
      "costmap",
      [](const py::array& heights, double resolution, std::optional<double> g_max,
         std::optional<double> robot_radius, std::optional<double> cost_weight,
         std::optional<double> influence, std::optional<int> cluster_size,
         std::optional<int> frontier_min_cells, std::optional<std::string> robot) {
        return costmap(heights, resolution,
                       {g_max, robot_radius, cost_weight, influence, cluster_size,
                        frontier_min_cells, std::nullopt, std::move(robot)});
      },
      py::arg("heights"), py::arg("resolution"), py::kw_only(), py::arg("g_max") = py::none(),
      py::arg("robot_radius") = py::none(), py::arg("cost_weight") = py::none(),
      py::arg("influence") = py::none(), py::arg("cluster_size") = py::none(),
      py::arg("frontier_min_cells") = py::none(), py::arg("robot") = py::none(),
      "The terrain layers of an elevation grid, as `burrow costmap` computes them.\n\n"
      "heights: a 2-D float array, element [i][j] the height of cell (i, j) in metres, NaN "
      "where unknown (ElevationMap.heights() gives one). resolution: the cell size, metres. "
      "g_max (default 0.1 m), robot_radius (0.3 m), cost_weight (1.0), influence (1.0 m), "
      "cluster_size (20 cells), frontier_min_cells (1): as burrow costmap's --gmax, "
      "--robot-radius, --cost-weight, --influence and --cluster-size. robot: 'wheeled' or "
      "'hexapod' starts from the terrain configuration that robot's missions use (its g_max and "
      "radius, and unknown gaps bridged for planning) instead of burrow costmap's defaults.\n\n"
      "Returns a dict of (rows, cols) arrays, each element the cell's: 'traversable' (uint8: 0 "
      "untraversable, 1 traversable, 2 unknown, 3 unknown but bridged), 'grown' (uint8: 0, 1, 2 "
      "after growing by robot_radius), 'distance' (float32 metres to the nearest untraversable "
      "cell, inf if none), 'cost' (float32, the cost map where grown is 1, NaN elsewhere), "
      "'frontiers' (uint8, 1 for frontier cells); and 'clusters', a list of dicts with 'id', "
      "'size', 'representative' (i, j) and 'cells' ((size, 2) int32). Raises ValueError for a "
      "bad array (an infinite height included) or option.");
  m.def(
      "plan",
      [](const py::array& heights, double resolution, std::tuple<std::int64_t, std::int64_t> start,
         std::tuple<std::int64_t, std::int64_t> goal, std::tuple<double, double> origin,
         std::optional<double> g_max, std::optional<double> robot_radius,
         std::optional<double> cost_weight, std::optional<double> influence,
         std::optional<int> max_expansions, std::optional<std::string> robot) {
        return plan(heights, resolution, start, goal, origin,
                    {g_max, robot_radius, cost_weight, influence, std::nullopt, std::nullopt,
                     max_expansions, std::move(robot)});
      },
      py::arg("heights"), py::arg("resolution"), py::arg("start"), py::arg("goal"), py::kw_only(),
      py::arg("origin") = py::make_tuple(0.0, 0.0), py::arg("g_max") = py::none(),
      py::arg("robot_radius") = py::none(), py::arg("cost_weight") = py::none(),
      py::arg("influence") = py::none(), py::arg("max_expansions") = py::none(),
      py::arg("robot") = py::none(),
      "The cheapest path between two cells of an elevation grid (A*), as `burrow plan` finds "
      "it.\n\n"
      "heights, resolution, g_max, robot_radius, cost_weight, influence, robot: as costmap(). "
      "start, goal: cells (i, j), indices into heights. max_expansions: the A* budget (default "
      "20000, 0 unlimited). origin: the map coordinates of cell (0, 0)'s corner, for 'path_xy' "
      "only (ElevationMap.heights() returns it beside the array).\n\n"
      "Returns a dict: 'found' (bool), 'cost' (the path's cost, None when not found), "
      "'length_m', 'expansions', 'path' ((K, 2) int64 cells, start to goal inclusive, (0, 2) "
      "when not found) and 'path_xy' ((K, 2) float64, the path's cell centres in metres). "
      "Raises ValueError for a bad array or option, or when start or goal is outside the grid, "
      "unknown or not traversable.");
}

}  // namespace burrow::python
