#include "burrow/ros/mapping_backend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "burrow/explore/explorer.h"
#include "burrow/explore/replay.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/report/outputs.h"
#include "burrow/ros/node_save.h"
#include "burrow/ros/offline_map.h"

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

class Backend final : public MappingBackend {
 public:
  Backend(const NodeParams& params, const explore::ExplorerConfig& config,
          map::ElevationMap storage)
      : params_(params),
        explorer_(config, std::move(storage)),
        cost_weight_(config.terrain.cost_weight) {}

  void restore(explore::ExplorerMemory memory) { explorer_.restore_memory(std::move(memory)); }
  // The save at `path` is the one this backend wrote or resumed from (see rotate_save).
  void own_save_at(const std::string& path) { own_save_ = path; }

  void integrate(const sensor::StampedCloud& cloud) override {
    explore::integrate_recorded(explorer_, cloud);
    last_ = explore::robot_pose_of(cloud);
    ++clouds_;
    last_stamp_ = cloud.stamp_s;
    for (const map::CellMeasurement& m : explorer_.last_measurements()) {
      const auto t = tile_of(m.index);
      if (changed_.empty() || changed_.back() != t) changed_.push_back(t);
    }
    // Kept small between two takes: a cloud writes the same few tiles thousands of times.
    if (changed_.size() > 4096) unique_tiles(changed_);
  }

  std::vector<ElevationCell> window_cells() const override {
    std::vector<ElevationCell> out;
    const map::CellBox w = explorer_.map().window();
    for (std::int32_t i = w.min.i; i < w.max.i; ++i) {
      for (std::int32_t j = w.min.j; j < w.max.j; ++j) {
        if (auto c = explorer_.map().find(map::CellIndex{i, j})) out.push_back(cell_of({i, j}, *c));
      }
    }
    return out;
  }

  std::vector<ElevationTile> take_changed_tiles() override {
    unique_tiles(changed_);
    std::vector<ElevationTile> out;
    for (const auto& [ti, tj] : changed_) out.push_back(tile(ti, tj));
    changed_.clear();
    return out;
  }

  std::vector<ElevationTile> all_tiles() const override {
    std::vector<std::pair<std::int32_t, std::int32_t>> tiles;
    explorer_.map().for_each_known(
        [&](map::CellIndex c, const map::Cell&) { tiles.push_back(tile_of(c)); });
    unique_tiles(tiles);
    std::vector<ElevationTile> out;
    for (const auto& [ti, tj] : tiles) out.push_back(tile(ti, tj));
    return out;
  }
  std::int64_t clouds() const override { return clouds_; }
  std::optional<double> last_cloud_stamp() const override { return last_stamp_; }
  void resume_counts(std::int64_t clouds, std::optional<double> last_stamp) {
    clouds_ = clouds;
    last_stamp_ = last_stamp;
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

  std::string save(const std::string& path) override {
    rotate_save(path, own_save_ && *own_save_ == path);
    own_save_.reset();  // until the new pair is complete
    const SaveFiles files = current_save(path);
    SavedState state;
    state.map_file_checksum = io::save_map(files.map, explorer_.map());
    state.known_cells = explorer_.map().known_cells();
    state.content_checksum = map::content_checksum(explorer_.map());
    state.params = params_;
    state.clouds = clouds_;
    state.last_cloud_stamp_s = last_stamp_;
    if (params_.mode == "exploration") state.explorer = explorer_.core().memory_state();
    const std::string text = node_state_json(state).dump(1) + "\n";
    io::write_file_atomically(files.state, text.data(), text.size(), "save");
    own_save_ = path;
    return std::to_string(state.known_cells) + " known cells, checksum " +
           report::hex64(state.content_checksum);
  }
  std::size_t known_cells() const override { return explorer_.map().known_cells(); }
  std::size_t memory_bytes() const override { return explorer_.map().memory().bytes; }

 private:
  NodeParams params_;
  explore::Explorer explorer_;
  double cost_weight_;
  std::optional<std::string> own_save_;
  static std::pair<std::int32_t, std::int32_t> tile_of(map::CellIndex c) {
    // Floor division: tile -1 holds cells -32 .. -1.
    const auto floor_div = [](std::int32_t v) {
      return v >= 0 ? v / kElevationTileCells : -((-v - 1) / kElevationTileCells) - 1;
    };
    return {floor_div(c.i), floor_div(c.j)};
  }
  static void unique_tiles(std::vector<std::pair<std::int32_t, std::int32_t>>& tiles) {
    std::sort(tiles.begin(), tiles.end());
    tiles.erase(std::unique(tiles.begin(), tiles.end()), tiles.end());
  }
  ElevationCell cell_of(map::CellIndex c, const map::Cell& v) const {
    const map::Point2 p = explorer_.map().geometry().centre_of(c);
    return {static_cast<float>(p.x), static_cast<float>(p.y), v.height, v.variance};
  }
  ElevationTile tile(std::int32_t ti, std::int32_t tj) const {
    ElevationTile t{ti, tj, {}};
    const std::int32_t n = kElevationTileCells;
    for (std::int32_t i = ti * n; i < ti * n + n; ++i) {
      for (std::int32_t j = tj * n; j < tj * n + n; ++j) {
        if (auto c = explorer_.map().find(map::CellIndex{i, j})) {
          t.cells.push_back(cell_of({i, j}, *c));
        }
      }
    }
    return t;
  }

  std::int64_t clouds_ = 0;
  std::optional<double> last_stamp_;
  std::vector<std::pair<std::int32_t, std::int32_t>> changed_;  // tiles written, with repeats
  control::Pose2 last_;
};

}  // namespace

std::unique_ptr<MappingBackend> make_mapping_backend(const NodeParams& params,
                                                     std::string* report) {
  validate(params);
  const explore::ExplorerConfig config = explorer_config(params);
  const std::string resume_path =
      params.resume_path.empty() ? params.save_path : params.resume_path;
  std::optional<CheckedSave> saved;
  if (params.resume) {
    saved = find_save(resume_path);
    if (saved) check_resumable(saved->state, params);
  }
  if (report) report->clear();
  map::ElevationMap storage(storage_kind(params), map::MapGeometry(config.terrain.resolution),
                            config.window);
  if (saved) {
    io::load_map_into(saved->files.map, storage);
    const std::uint64_t checksum = map::content_checksum(storage);
    if (checksum != saved->state.content_checksum) {
      throw std::runtime_error(quoted_path(saved->files.map) + " holds a map of checksum " +
                               report::hex64(checksum) + ", its state says " +
                               report::hex64(saved->state.content_checksum));
    }
  }
  auto backend = std::make_unique<Backend>(params, config, std::move(storage));
  if (!saved) return backend;
  const bool with_memory = saved->state.explorer && params.mode == "exploration";
  if (with_memory) backend->restore(*saved->state.explorer);
  backend->resume_counts(saved->state.clouds, saved->state.last_cloud_stamp_s);
  // The pair resumed from is the current one at save_path: the next save keeps it.
  const SaveFiles own = current_save(params.save_path);
  if (saved->files.map == own.map && saved->files.state == own.state) {
    backend->own_save_at(params.save_path);
  }
  if (report) {
    *report = "resumed " + std::to_string(saved->state.known_cells) + " known cells (checksum " +
              report::hex64(saved->state.content_checksum) + ", " +
              std::to_string(saved->state.clouds) + " clouds) from " +
              quoted_path(saved->files.map) + (with_memory ? " with the explorer's memory" : "");
  }
  return backend;
}

}  // namespace burrow::ros
