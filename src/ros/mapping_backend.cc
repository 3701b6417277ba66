#include "ros/mapping_backend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "explore/explorer.h"
#include "explore/replay.h"
#include "io/map_file.h"
#include "map/checksum.h"
#include "ros/offline_map.h"

namespace burrow::ros {
namespace {

GridLayer empty_layer(const terrain::TerrainLayers& layers, double resolution) {
  GridLayer g;
  g.resolution = resolution;
  g.width = static_cast<std::uint32_t>(layers.box.rows());   // along x (index i)
  g.height = static_cast<std::uint32_t>(layers.box.cols());  // along y (index j)
  g.origin_x = layers.box.min.i * resolution;
  g.origin_y = layers.box.min.j * resolution;
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, -1);
  return g;
}

// Layer element k is row-major over (i, j); the grid is row-major over (j, i).
std::size_t grid_index(const terrain::TerrainLayers& layers, std::size_t k) {
  const auto cols = static_cast<std::size_t>(layers.box.cols());
  const auto rows = static_cast<std::size_t>(layers.box.rows());
  return (k % cols) * rows + k / cols;
}

std::int8_t class_value(std::uint8_t code) {
  if (code == terrain::kTraversable) return 0;
  if (code == terrain::kUntraversable) return 100;
  return -1;
}

Eigen::Vector2d xy(map::Point2 p) {
  return {p.x, p.y};
}

template <map::ElevationStorage S>
class Backend final : public MappingBackend {
 public:
  Backend(const explore::ExplorerConfig& config, S storage)
      : explorer_(config, std::move(storage)), cost_weight_(config.terrain.cost_weight) {}

  void integrate(const sensor::StampedCloud& cloud) override {
    explore::integrate_recorded(explorer_, cloud);
    last_ = explore::robot_pose_of(cloud);
  }
  void decide(const std::optional<PlanarPose>& robot, double time_s) override {
    explorer_.decide(robot ? control::Pose2{robot->x, robot->y, robot->yaw} : last_, time_s);
  }
  Velocity command(const PlanarPose& robot) override {
    const control::Twist t = explorer_.command({robot.x, robot.y, robot.yaw});
    return {t.linear, t.angular};
  }
  bool finished() const override { return explorer_.finished(); }

  ExplorationView view() const override {
    const terrain::TerrainLayers& layers = explorer_.layers();
    const map::MapGeometry& geometry = explorer_.map().geometry();
    const double r = geometry.resolution();
    ExplorationView v;
    v.traversability = empty_layer(layers, r);
    v.cost = empty_layer(layers, r);
    const std::size_t n = layers.cells();
    if (layers.traversable.size() == n) {
      for (std::size_t k = 0; k < n; ++k) {
        v.traversability.data[grid_index(layers, k)] = class_value(layers.traversable[k]);
      }
    }
    if (layers.grown.size() == n && layers.cost.size() == n) {
      for (std::size_t k = 0; k < n; ++k) {
        std::int8_t c = class_value(layers.grown[k]);
        if (c == 0 && cost_weight_ > 0.0 && std::isfinite(layers.cost[k])) {
          c = static_cast<std::int8_t>(
              std::lround(98.0 * std::clamp(layers.cost[k] / cost_weight_, 0.0, 1.0)));
        }
        v.cost.data[grid_index(layers, k)] = c;
      }
    }
    if (layers.frontier.size() == n) {
      for (std::size_t k = 0; k < n; ++k) {
        if (layers.frontier[k])
          v.frontier_cells.push_back(xy(geometry.centre_of(layers.cell_at(k))));
      }
    }
    for (const auto& c : explorer_.clusters()) {
      v.cluster_representatives.push_back(xy(geometry.centre_of(c.representative)));
    }
    for (const auto& f : explorer_.memory().frontiers())
      v.remembered_frontiers.push_back(xy(f.position));
    for (const auto& g : explorer_.goals()) v.goals.push_back(xy(g.goal));
    for (const auto& p : explorer_.path()) v.path.push_back(xy(p));
    return v;
  }

  std::vector<Eigen::Vector3f> elevation_cells() const override {
    std::vector<Eigen::Vector3f> out;
    out.reserve(explorer_.map().known_cells());
    const map::MapGeometry& g = explorer_.map().geometry();
    explorer_.map().for_each_known([&](map::CellIndex c, const map::Cell& cell) {
      const map::Point2 p = g.centre_of(c);
      out.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), cell.height);
    });
    return out;
  }

  std::string save(const std::string& path) const override {
    io::save_map(path, explorer_.map());
    char checksum[32];
    std::snprintf(checksum, sizeof checksum, "%016llx",
                  static_cast<unsigned long long>(map::content_checksum(explorer_.map())));
    return std::to_string(explorer_.map().known_cells()) + " known cells, checksum " + checksum;
  }
  std::size_t known_cells() const override { return explorer_.map().known_cells(); }

 private:
  explore::Explorer<S> explorer_;
  double cost_weight_;
  control::Pose2 last_;
};

}  // namespace

std::unique_ptr<MappingBackend> make_mapping_backend(const NodeParams& params) {
  validate(params);
  const explore::ExplorerConfig config = explorer_config(params);
  return map::with_storage(storage_kind(params), map::MapGeometry(config.terrain.resolution),
                           config.window, [&](auto& storage) -> std::unique_ptr<MappingBackend> {
                             using S = std::remove_cvref_t<decltype(storage)>;
                             return std::make_unique<Backend<S>>(config, std::move(storage));
                           });
}

}  // namespace burrow::ros
