#include "burrow/sim/ground_truth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "burrow/terrain/config.h"

namespace burrow::sim {

namespace {

constexpr int kTileBits = 6;
constexpr std::int32_t kTileSize = 1 << kTileBits;  // cells per tile side
constexpr std::int32_t kTileMask = kTileSize - 1;
constexpr std::size_t kTileCells = static_cast<std::size_t>(kTileSize) * kTileSize;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("ground truth: " + what);
}

}  // namespace

// Tiles of kTileSize^2 cells over the world's bounding box, allocated where floor discovery
// goes: a height and a flag byte per cell (5 bytes), so a network of tunnels costs what its
// tunnels' neighbourhood costs, not its bounding box.
struct GroundTruth::Tiles {
  struct Tile {
    std::array<float, kTileCells> height;
    std::array<std::uint8_t, kTileCells> flags{};
  };
  std::int32_t ti0 = 0, tj0 = 0;  // tile coordinates of index (0, 0)
  std::int32_t nti = 0, ntj = 0;
  std::vector<std::int32_t> index;  // nti * ntj, -1 where not allocated
  std::vector<std::unique_ptr<Tile>> tiles;

  static std::int32_t tile_of(std::int32_t c) { return c >> kTileBits; }  // floor division
  static std::size_t offset(map::CellIndex c) {
    return static_cast<std::size_t>((c.i & kTileMask) << kTileBits | (c.j & kTileMask));
  }

  // The slot of the tile holding c in `index`, or -1 outside the grid.
  std::int64_t slot(map::CellIndex c) const {
    const std::int32_t ti = tile_of(c.i) - ti0;
    const std::int32_t tj = tile_of(c.j) - tj0;
    if (ti < 0 || tj < 0 || ti >= nti || tj >= ntj) return -1;
    return std::int64_t{ti} * ntj + tj;
  }
  Tile* find(map::CellIndex c) const {  // nullptr where not allocated
    const std::int64_t s = slot(c);
    if (s < 0) return nullptr;
    const std::int32_t k = index[static_cast<std::size_t>(s)];
    return k < 0 ? nullptr : tiles[static_cast<std::size_t>(k)].get();
  }
  Tile* get(map::CellIndex c) {  // allocates; nullptr outside the grid
    const std::int64_t s = slot(c);
    if (s < 0) return nullptr;
    std::int32_t& k = index[static_cast<std::size_t>(s)];
    if (k < 0) {
      k = static_cast<std::int32_t>(tiles.size());
      auto t = std::make_unique<Tile>();
      t->height.fill(std::numeric_limits<float>::quiet_NaN());
      tiles.push_back(std::move(t));
    }
    return tiles[static_cast<std::size_t>(k)].get();
  }
  std::uint8_t flags(map::CellIndex c) const {
    const Tile* t = find(c);
    return t ? t->flags[offset(c)] : 0;
  }
  // The cell of tile slot s at offset o.
  map::CellIndex cell_at(std::size_t s, std::size_t o) const {
    const auto ti = static_cast<std::int32_t>(s / static_cast<std::size_t>(ntj)) + ti0;
    const auto tj = static_cast<std::int32_t>(s % static_cast<std::size_t>(ntj)) + tj0;
    return {ti * kTileSize + static_cast<std::int32_t>(o >> kTileBits),
            tj * kTileSize + static_cast<std::int32_t>(o & kTileMask)};
  }
};

GroundTruth::GroundTruth() = default;
GroundTruth::~GroundTruth() = default;
GroundTruth::GroundTruth(GroundTruth&&) noexcept = default;
GroundTruth& GroundTruth::operator=(GroundTruth&&) noexcept = default;

std::optional<float> GroundTruth::floor_height(map::CellIndex c) const {
  if (!tiles_) return std::nullopt;
  const Tiles::Tile* t = tiles_->find(c);
  if (!t) return std::nullopt;
  const std::size_t o = Tiles::offset(c);
  if (!(t->flags[o] & kFloor)) return std::nullopt;
  return t->height[o];
}

std::optional<float> GroundTruth::floor_height_at(double x, double y) const {
  const auto c = geometry_.try_index_of(x, y);
  return c ? floor_height(*c) : std::nullopt;
}

std::uint8_t GroundTruth::flags(map::CellIndex c) const {
  return tiles_ ? tiles_->flags(c) : 0;
}

bool GroundTruth::is_traversable(map::CellIndex c) const {
  const std::uint8_t f = flags(c);
  return (f & kFloor) && !(f & (kSteep | kGrown));
}

bool GroundTruth::is_reachable(map::CellIndex c) const {
  return flags(c) & kReachable;
}

double GroundTruth::reachable_area_m2() const {
  const double r = geometry_.resolution();
  return static_cast<double>(reachable_cells_) * r * r;
}

std::size_t GroundTruth::memory_bytes() const {
  if (!tiles_) return sizeof(*this);
  return sizeof(*this) + sizeof(Tiles) + tiles_->index.capacity() * sizeof(std::int32_t) +
         tiles_->tiles.capacity() * sizeof(void*) + tiles_->tiles.size() * sizeof(Tiles::Tile);
}

void GroundTruth::visit_flagged(std::uint8_t bit, void (*fn)(void*, map::CellIndex),
                                void* ctx) const {
  if (!tiles_) return;
  for (std::size_t s = 0; s < tiles_->index.size(); ++s) {
    const std::int32_t k = tiles_->index[s];
    if (k < 0) continue;
    const Tiles::Tile& t = *tiles_->tiles[static_cast<std::size_t>(k)];
    for (std::size_t o = 0; o < kTileCells; ++o) {
      if (t.flags[o] & bit) fn(ctx, tiles_->cell_at(s, o));
    }
  }
}

namespace {

// Floor discovery, equation (3), growing and the flood fill, over GroundTruth's tiles.
class Builder {
 public:
  Builder(const World& world, const GroundTruthConfig& config, GroundTruth::Tiles& tiles)
      : world_(world), config_(config), geometry_(config.resolution), tiles_(tiles) {}

  struct Result {
    std::int64_t floor = 0, traversable = 0, reachable = 0;
    map::CellBox box{};
    map::CellIndex start{};
    bool start_found = false;
    bool truncated = false;
  };

  Result run() {
    Result r;
    const StartPose start = config_.start.value_or(world_.start());
    const auto start_cell = geometry_.try_index_of(start.x, start.y);
    if (!start_cell) return r;
    setup_tiles();
    const std::optional<double> start_z = start.z ? start.z : world_.start().z;
    if (!discover(*start_cell, start_z, r)) return r;
    classify();
    grow();
    const auto seed = traversable_start(*start_cell, start);
    count_traversable(r);
    if (!seed) return r;
    r.start = *seed;
    r.start_found = true;
    flood(*seed, r);
    return r;
  }

 private:
  using Tile = GroundTruth::Tiles::Tile;

  void setup_tiles() {
    const double res = geometry_.resolution();
    const Eigen::Vector3d lo = world_.bounds_min();
    const Eigen::Vector3d hi = world_.bounds_max();
    auto cell = [&](double v) {
      return static_cast<std::int32_t>(std::clamp(std::floor(v / res), -2.0e9, 2.0e9));
    };
    const std::int32_t i0 = cell(lo.x()) - 2;
    const std::int32_t i1 = cell(hi.x()) + 2;
    const std::int32_t j0 = cell(lo.y()) - 2;
    const std::int32_t j1 = cell(hi.y()) + 2;
    tiles_.ti0 = GroundTruth::Tiles::tile_of(i0);
    tiles_.tj0 = GroundTruth::Tiles::tile_of(j0);
    tiles_.nti = GroundTruth::Tiles::tile_of(i1) - tiles_.ti0 + 1;
    tiles_.ntj = GroundTruth::Tiles::tile_of(j1) - tiles_.tj0 + 1;
    tiles_.index.assign(static_cast<std::size_t>(tiles_.nti) * tiles_.ntj, -1);
  }

  // The cell's height and flags, allocating its tile; nullptr outside the world's box (which
  // holds no floor).
  Tile* tile(map::CellIndex c) { return tiles_.get(c); }

  // From floor cell `from` at height h into its 4-neighbour `to`: nothing when a wall stands
  // between them, when there is no floor within max_step above h to max_drop below it, or too
  // little headroom over the floor found.
  std::optional<float> probe(map::CellIndex from, double h, map::CellIndex to) const {
    const map::Point2 a = geometry_.centre_of(from);
    const map::Point2 b = geometry_.centre_of(to);
    const double z0 = h + config_.max_step;
    const double res = geometry_.resolution();
    const Eigen::Vector3d dir((b.x - a.x) / res, (b.y - a.y) / res, 0.0);
    if (world_.raycast({a.x, a.y, z0}, dir, res)) return std::nullopt;
    const auto z = world_.floor_below(b.x, b.y, z0, config_.max_step + config_.max_drop);
    if (!z) return std::nullopt;
    if (config_.min_headroom > 0.0 &&
        world_.raycast({b.x, b.y, *z + kHeadroomLift}, {0.0, 0.0, 1.0},
                       config_.min_headroom - kHeadroomLift)) {
      return std::nullopt;
    }
    return static_cast<float>(*z);
  }

  bool discover(map::CellIndex start, std::optional<double> start_z, Result& r) {
    const map::Point2 c = geometry_.centre_of(start);
    // The start cell's floor: under its centre, near the start's floor height (or, without
    // one, the highest surface under the world's top).
    std::optional<double> z;
    if (start_z) {
      z = world_.floor_below(c.x, c.y, *start_z + config_.max_step,
                             config_.max_step + config_.max_drop);
    } else {
      z = world_.floor_below(c.x, c.y, world_.bounds_max().z() + 1.0,
                             world_.bounds_max().z() - world_.bounds_min().z() + 2.0);
    }
    Tile* t = z ? tile(start) : nullptr;
    if (!t) return false;
    mark_floor(t, start, static_cast<float>(*z), r);
    queue_.clear();
    queue_.push_back(start);
    static constexpr std::array<std::array<std::int32_t, 2>, 4> kSteps{
        {{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
    for (std::size_t head = 0; head < queue_.size(); ++head) {
      const map::CellIndex from = queue_[head];
      const double h = tiles_.find(from)->height[GroundTruth::Tiles::offset(from)];
      for (const auto& s : kSteps) {
        const map::CellIndex to{from.i + s[0], from.j + s[1]};
        Tile* tt = tile(to);
        if (!tt) continue;
        std::uint8_t& f = tt->flags[GroundTruth::Tiles::offset(to)];
        if (f & GroundTruth::kFloor) continue;
        if (r.floor >= config_.max_cells) {
          r.truncated = true;
          f |= GroundTruth::kWall;
          continue;
        }
        if (const auto hz = probe(from, h, to)) {
          f = static_cast<std::uint8_t>(f & ~GroundTruth::kWall);
          mark_floor(tt, to, *hz, r);
          queue_.push_back(to);
        } else {
          f |= GroundTruth::kWall;
        }
      }
    }
    queue_.clear();
    queue_.shrink_to_fit();
    return true;
  }

  void mark_floor(Tile* t, map::CellIndex c, float z, Result& r) {
    const std::size_t o = GroundTruth::Tiles::offset(c);
    t->height[o] = z;
    t->flags[o] |= GroundTruth::kFloor;
    ++r.floor;
    r.box = r.box.united(map::CellBox::single(c));
  }

  template <class F>
  void for_each(std::uint8_t bit, F&& f) {
    for (std::size_t s = 0; s < tiles_.index.size(); ++s) {
      const std::int32_t k = tiles_.index[s];
      if (k < 0) continue;
      Tile& t = *tiles_.tiles[static_cast<std::size_t>(k)];
      for (std::size_t o = 0; o < kTileCells; ++o) {
        if (t.flags[o] & bit) f(tiles_.cell_at(s, o), t, o);
      }
    }
  }

  // Equation (3) over the floor raster: known 4-neighbours are floor cells, and walls, which the
  // map sees as cells far higher than the floor (the wall's points), so a floor cell next to a
  // wall is untraversable as it is in the map.
  void classify() {
    for_each(GroundTruth::kFloor, [&](map::CellIndex c, Tile& t, std::size_t o) {
      const double h = t.height[o];
      double worst = 0.0;
      for (const map::CellIndex n : {map::CellIndex{c.i - 1, c.j}, map::CellIndex{c.i + 1, c.j},
                                     map::CellIndex{c.i, c.j - 1}, map::CellIndex{c.i, c.j + 1}}) {
        const Tile* tn = tiles_.find(n);
        if (!tn) continue;
        const std::size_t on = GroundTruth::Tiles::offset(n);
        const std::uint8_t fn = tn->flags[on];
        if (fn & GroundTruth::kFloor) {
          worst = std::max(worst, std::abs(h - static_cast<double>(tn->height[on])));
        } else if (fn & GroundTruth::kWall) {
          worst = std::numeric_limits<double>::infinity();
        }
      }
      if (worst > config_.g_max) t.flags[o] |= GroundTruth::kSteep;
    });
  }

  bool is_source(std::uint8_t f) const {
    return (f & GroundTruth::kSteep) || ((f & GroundTruth::kWall) && !(f & GroundTruth::kFloor));
  }

  // Growing as the map grows (terrain::grow_obstacles): every floor cell within the robot radius
  // of an untraversable cell's centre (d^2 <= the same limit in cells^2). Walls count as
  // untraversable cells, as the map sees them. Only sources next to a non-source floor cell
  // stamp: the nearest source of any cell is one of those.
  void grow() {
    terrain::TerrainConfig tc;
    tc.resolution = config_.resolution;
    tc.robot_radius = config_.robot_radius;
    const std::int64_t limit = terrain::grow_limit_squared_cells(tc);
    const auto reach = static_cast<std::int32_t>(std::floor(std::sqrt(static_cast<double>(limit))));
    std::vector<std::array<std::int32_t, 2>> disc;
    for (std::int32_t di = -reach; di <= reach; ++di) {
      for (std::int32_t dj = -reach; dj <= reach; ++dj) {
        if (std::int64_t{di} * di + std::int64_t{dj} * dj <= limit) disc.push_back({di, dj});
      }
    }
    std::vector<map::CellIndex> sources;
    for_each(GroundTruth::kFloor | GroundTruth::kWall, [&](map::CellIndex c, Tile& t,
                                                           std::size_t o) {
      if (!is_source(t.flags[o])) return;
      for (const map::CellIndex n : {map::CellIndex{c.i - 1, c.j}, map::CellIndex{c.i + 1, c.j},
                                     map::CellIndex{c.i, c.j - 1}, map::CellIndex{c.i, c.j + 1}}) {
        const std::uint8_t fn = tiles_.flags(n);
        if ((fn & GroundTruth::kFloor) && !is_source(fn)) {
          sources.push_back(c);
          return;
        }
      }
    });
    for (const map::CellIndex c : sources) {
      for (const auto& d : disc) {
        const map::CellIndex n{c.i + d[0], c.j + d[1]};
        Tile* tn = tiles_.find(n);
        if (!tn) continue;
        const std::size_t on = GroundTruth::Tiles::offset(n);
        if (tn->flags[on] & GroundTruth::kFloor) tn->flags[on] |= GroundTruth::kGrown;
      }
    }
  }

  bool traversable(map::CellIndex c) const {
    const std::uint8_t f = tiles_.flags(c);
    return (f & GroundTruth::kFloor) && !(f & (GroundTruth::kSteep | GroundTruth::kGrown));
  }

  void count_traversable(Result& r) {
    for_each(GroundTruth::kFloor, [&](map::CellIndex c, Tile&, std::size_t) {
      if (traversable(c)) ++r.traversable;
    });
  }

  // The start's cell, or the traversable cell nearest to the start position within the robot
  // radius + 0.5 m (a start placed by hand against a wall).
  std::optional<map::CellIndex> traversable_start(map::CellIndex c, const StartPose& start) const {
    if (traversable(c)) return c;
    const std::int32_t reach = geometry_.cells_for(config_.robot_radius + 0.5);
    std::optional<map::CellIndex> best;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::int32_t di = -reach; di <= reach; ++di) {
      for (std::int32_t dj = -reach; dj <= reach; ++dj) {
        const map::CellIndex n{c.i + di, c.j + dj};
        if (!traversable(n)) continue;
        const map::Point2 p = geometry_.centre_of(n);
        const double d2 = (p.x - start.x) * (p.x - start.x) + (p.y - start.y) * (p.y - start.y);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = n;
        }
      }
    }
    return best;
  }

  // 8-neighbourhood without corner cutting, as terrain::PathPlanner moves.
  void flood(map::CellIndex seed, Result& r) {
    auto mark = [&](map::CellIndex c) {
      Tile* t = tiles_.get(c);
      t->flags[GroundTruth::Tiles::offset(c)] |= GroundTruth::kReachable;
      ++r.reachable;
      queue_.push_back(c);
    };
    auto open = [&](map::CellIndex c) {
      return traversable(c) && !(tiles_.flags(c) & GroundTruth::kReachable);
    };
    queue_.clear();
    mark(seed);
    for (std::size_t head = 0; head < queue_.size(); ++head) {
      const map::CellIndex c = queue_[head];
      for (std::int32_t di = -1; di <= 1; ++di) {
        for (std::int32_t dj = -1; dj <= 1; ++dj) {
          if (di == 0 && dj == 0) continue;
          const map::CellIndex n{c.i + di, c.j + dj};
          if (!open(n)) continue;
          if (di != 0 && dj != 0 &&
              !(traversable({c.i + di, c.j}) && traversable({c.i, c.j + dj}))) {
            continue;
          }
          mark(n);
        }
      }
    }
    queue_.clear();
    queue_.shrink_to_fit();
  }

  static constexpr double kHeadroomLift = 0.02;

  const World& world_;
  const GroundTruthConfig& config_;
  map::MapGeometry geometry_;
  GroundTruth::Tiles& tiles_;
  std::vector<map::CellIndex> queue_;
};

}  // namespace

GroundTruth compute_ground_truth(const World& world, const GroundTruthConfig& config) {
  auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  require(std::isfinite(config.resolution) && config.resolution > 0.0,
          "resolution must be positive");
  require(finite_non_negative(config.g_max), "g_max must be >= 0");
  require(finite_non_negative(config.robot_radius), "robot radius must be >= 0");
  require(finite_non_negative(config.max_step), "max step must be >= 0");
  require(finite_non_negative(config.max_drop), "max drop must be >= 0");
  require(finite_non_negative(config.min_headroom), "headroom must be >= 0");
  require(config.robot_radius / config.resolution < 1000.0, "robot radius is too many cells");
  GroundTruth gt;
  gt.geometry_ = map::MapGeometry(config.resolution);
  gt.config_ = config;
  gt.tiles_ = std::make_unique<GroundTruth::Tiles>();
  Builder builder(world, config, *gt.tiles_);
  const Builder::Result r = builder.run();
  gt.floor_cells_ = r.floor;
  gt.traversable_cells_ = r.traversable;
  gt.reachable_cells_ = r.reachable;
  gt.floor_box_ = r.box;
  gt.start_cell_ = r.start;
  gt.start_found_ = r.start_found;
  gt.truncated_ = r.truncated;
  return gt;
}

}  // namespace burrow::sim
