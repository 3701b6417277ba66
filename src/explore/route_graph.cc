#include "burrow/explore/route_graph.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

#include "burrow/explore/layer_queries.h"

namespace burrow::explore {

namespace {

// The robot's cell is untraversable by equation (3) itself, not only by growing.
bool on_mapped_wall(const terrain::TerrainLayers& layers, const map::MapGeometry& geometry,
                    map::Point2 robot) {
  const std::optional<map::CellIndex> c = geometry.try_index_of(robot);
  return c && layers.contains(*c) &&
         layers.traversable[layers.offset(*c)] == terrain::kUntraversable;
}

}  // namespace

RouteGraph::RouteGraph(const RouteGraphConfig& config) : config_(config) {
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(config.node_spacing_m) && config.node_spacing_m > 0.0)) {
    throw std::invalid_argument("RouteGraph: node_spacing_m must be finite and positive");
  }
  if (!(finite(config.min_separation_m) && config.min_separation_m >= 0.0 &&
        config.min_separation_m <= config.node_spacing_m)) {
    throw std::invalid_argument("RouteGraph: min_separation_m must lie in [0, node_spacing_m]");
  }
  if (!(finite(config.link_radius_m) && config.link_radius_m >= 0.0)) {
    throw std::invalid_argument("RouteGraph: link_radius_m must be finite and >= 0");
  }
  // The per-scan queries reach at most the link radius or the spacing: a disc of that radius
  // touches at most 3 x 3 buckets.
  bucket_size_m_ = std::max(config.link_radius_m, config.node_spacing_m);
}

std::int64_t RouteGraph::bucket_coordinate(double v) const {
  // Poses are guarded to lie within 100 km of the origin, so this stays far inside int64.
  return static_cast<std::int64_t>(std::floor(v / bucket_size_m_));
}

std::int64_t RouteGraph::bucket_key(std::int64_t bx, std::int64_t by) const {
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(bx) << 32) ^
                                   (static_cast<std::uint64_t>(by) & 0xffffffffu));
}

template <class F>
void RouteGraph::for_each_within(map::Point2 p, double radius, F&& f) const {
  if (!(radius >= 0.0)) return;
  const double r2 = radius * radius;
  const std::int64_t x0 = bucket_coordinate(p.x - radius), x1 = bucket_coordinate(p.x + radius);
  const std::int64_t y0 = bucket_coordinate(p.y - radius), y1 = bucket_coordinate(p.y + radius);
  for (std::int64_t bx = x0; bx <= x1; ++bx) {
    for (std::int64_t by = y0; by <= y1; ++by) {
      const auto it = buckets_.find(bucket_key(bx, by));
      if (it == buckets_.end()) continue;
      for (const int n : it->second) {
        const double dx = positions_[n].x - p.x, dy = positions_[n].y - p.y;
        if (dx * dx + dy * dy <= r2) f(n);
      }
    }
  }
}

int RouteGraph::add_node(map::Point2 p) {
  nodes_.push_back({p, {}});
  positions_.push_back(p);
  const int id = static_cast<int>(nodes_.size()) - 1;
  buckets_[bucket_key(bucket_coordinate(p.x), bucket_coordinate(p.y))].push_back(id);
  return id;
}

void RouteGraph::link(int a, int b) {
  if (a == b) return;
  auto insert = [](std::vector<int>& links, int n) {
    const auto it = std::lower_bound(links.begin(), links.end(), n);
    if (it != links.end() && *it == n) return false;
    links.insert(it, n);
    return true;
  };
  if (insert(nodes_[a].links, b)) {
    insert(nodes_[b].links, a);
    ++edge_count_;
  }
}

std::size_t RouteGraph::cut_links_near(map::Point2 p, double radius) {
  auto near_segment = [&](map::Point2 a, map::Point2 b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    const double s =
        len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    const double ex = a.x + s * dx - p.x, ey = a.y + s * dy - p.y;
    return ex * ex + ey * ey <= radius * radius;
  };
  // Links cut before and still cut that pass the spot: cut once more.
  for (CutRecord& c : cut_links_) {
    if (!linked(c.a, c.b) && near_segment(nodes_[c.a].position, nodes_[c.b].position)) ++c.times;
  }
  std::size_t cut = 0;
  for (std::size_t a = 0; a < nodes_.size(); ++a) {
    std::vector<int>& links = nodes_[a].links;
    for (auto it = links.begin(); it != links.end();) {
      const auto b = static_cast<std::size_t>(*it);
      if (b > a && near_segment(nodes_[a].position, nodes_[b].position)) {
        std::vector<int>& back = nodes_[b].links;
        back.erase(std::lower_bound(back.begin(), back.end(), static_cast<int>(a)));
        pending_repair_.push_back({static_cast<int>(a), static_cast<int>(b), p, radius});
        const auto record =
            std::find_if(cut_links_.begin(), cut_links_.end(), [&](const CutRecord& c) {
              return c.a == static_cast<int>(a) && c.b == static_cast<int>(b);
            });
        if (record == cut_links_.end()) {
          cut_links_.push_back({static_cast<int>(a), static_cast<int>(b), 1});
        } else {
          ++record->times;  // linked again since (the robot joined the two nodes), cut again
        }
        it = links.erase(it);
        --edge_count_;
        ++cut;
      } else {
        ++it;
      }
    }
  }
  return cut;
}

std::size_t RouteGraph::repair_links(const terrain::TerrainLayers& layers,
                                     const map::MapGeometry& geometry) {
  auto in_layers = [&](map::Point2 p) {
    const std::optional<map::CellIndex> cell = geometry.try_index_of(p);
    return cell && layers.contains(*cell);
  };
  std::size_t added = 0;
  std::vector<CutLink> still_pending;
  for (const CutLink& cut : pending_repair_) {
    const map::Point2 a = nodes_[cut.a].position, b = nodes_[cut.b].position;
    if (!in_layers(a) || !in_layers(b)) {
      still_pending.push_back(cut);  // its lines cannot be checked yet
      continue;
    }
    const double len = distance(a, b);
    if (!(len > 0.0)) continue;
    const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
    // Offsets along the perpendicular, nearest first, one cell apart, on both sides.
    const double step = geometry.resolution();
    for (double s = cut.radius + step; s <= config_.link_radius_m; s += step) {
      bool joined = false;
      for (const double side : {1.0, -1.0}) {
        const map::Point2 p{cut.spot.x + side * s * nx, cut.spot.y + side * s * ny};
        if (segment_on_nodes(layers, geometry, a, p) && segment_on_nodes(layers, geometry, p, b)) {
          const int id = add_node(p);
          link(cut.a, id);
          link(id, cut.b);
          added += 2;
          joined = true;
          break;
        }
      }
      if (joined) break;
    }
  }
  pending_repair_ = std::move(still_pending);
  return added;
}

int RouteGraph::nearest(map::Point2 p) const {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const double dx = nodes_[k].position.x - p.x, dy = nodes_[k].position.y - p.y;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(k);
    }
  }
  return best;
}

int RouteGraph::nearest_within(map::Point2 p, double radius) const {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for_each_within(p, radius, [&](int n) {
    const double dx = positions_[n].x - p.x, dy = positions_[n].y - p.y;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2 || (d2 == best_d2 && n < best)) {
      best_d2 = d2;
      best = n;
    }
  });
  return best;
}

void RouteGraph::update(map::Point2 robot, const terrain::TerrainLayers& layers,
                        const map::MapGeometry& geometry) {
  if (nodes_.empty()) {
    attached_ = add_node(robot);
    last_clear_ = robot;
    return;
  }
  const map::Point2 a = nodes_[attached_].position;
  const double d = distance(a, robot);
  const bool passable = segment_passable(layers, geometry, a, robot);
  if (d <= config_.node_spacing_m && passable) {
    last_clear_ = robot;
    // Back at another node (a loop, or returning along the route): attach to it when it is
    // nearer, linking the two if the straight line between them is passable.
    const int n = nearest_within(robot, d);
    if (n >= 0 && n != attached_ && distance(nodes_[n].position, robot) < d &&
        segment_passable(layers, geometry, nodes_[n].position, robot)) {
      if (segment_passable(layers, geometry, a, nodes_[n].position)) link(attached_, n);
      attached_ = n;
    }
    return;
  }
  // Leaving the attached node's neighbourhood: join an existing node near the robot ...
  const int n = nearest_within(robot, config_.node_spacing_m);
  if (n >= 0 && n != attached_ && segment_passable(layers, geometry, nodes_[n].position, robot) &&
      segment_passable(layers, geometry, a, nodes_[n].position)) {
    link(attached_, n);
    attached_ = n;
    last_clear_ = robot;
    return;
  }
  // ... or lay a new one: where the robot is when the line back is passable, else at the last
  // position from which it was (the corner the robot has just driven round), when the robot is
  // in sight of that.
  map::Point2 p = robot;
  if (!passable && config_.min_separation_m == 0.0) {
    if (distance(last_clear_, a) >= geometry.resolution()) p = last_clear_;
  } else if (!passable) {
    if (distance(last_clear_, a) >= geometry.resolution() &&
        segment_passable(layers, geometry, last_clear_, robot)) {
      p = last_clear_;
    } else if (on_mapped_wall(layers, geometry, robot)) {
      // The map has a wall where the robot stands, as when drift smears a wall onto the floor
      // it drives on: no line to it passes, nothing can be checked from here, and a node a scan
      // would be laid. So the robot stays attached until it is the minimum separation away,
      // and the nodes along such a stretch are laid that far apart. (Next to an obstacle,
      // inside the grown band only, nodes are laid as elsewhere: there they trace the way
      // round it. Joining a node it comes near without a checked line, as a first form of
      // this rule did, made links past obstacles that the robot was then blocked on.)
      if (distance(robot, a) < config_.min_separation_m) return;
    }
  }
  const int id = add_node(p);
  link(attached_, id);  // the robot drove from the attached node to here
  for_each_within(p, config_.link_radius_m, [&](int m) {
    if (m == attached_ || m == id) return;
    if (segment_on_nodes(layers, geometry, p, nodes_[m].position)) link(id, m);
  });
  attached_ = id;
  last_clear_ = robot;
}

bool RouteGraph::linked(int a, int b) const {
  if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= nodes_.size()) return false;
  const std::vector<int>& links = nodes_[static_cast<std::size_t>(a)].links;
  return std::binary_search(links.begin(), links.end(), b);
}

RouteGraph::State RouteGraph::state() const {
  return {nodes_, attached_, last_clear_, pending_repair_, cut_links_};
}

void RouteGraph::restore(State state) {
  auto fail = [](const std::string& why) {
    throw std::invalid_argument("RouteGraph::restore: " + why);
  };
  const auto n = static_cast<int>(state.nodes.size());
  auto finite = [](map::Point2 p) { return std::isfinite(p.x) && std::isfinite(p.y); };
  std::size_t links = 0;
  for (int k = 0; k < n; ++k) {
    const RouteNode& node = state.nodes[static_cast<std::size_t>(k)];
    if (!finite(node.position)) fail("node " + std::to_string(k) + " is not finite");
    for (std::size_t l = 0; l < node.links.size(); ++l) {
      const int m = node.links[l];
      if (m < 0 || m >= n || m == k || (l > 0 && node.links[l - 1] >= m)) {
        fail("node " + std::to_string(k) + " has an invalid link list");
      }
      const auto& back = state.nodes[static_cast<std::size_t>(m)].links;
      if (!std::binary_search(back.begin(), back.end(), k)) {
        fail("link " + std::to_string(k) + "-" + std::to_string(m) + " is one-way");
      }
    }
    links += node.links.size();
  }
  if (n == 0 ? state.attached != -1 : (state.attached < 0 || state.attached >= n)) {
    fail("attached node " + std::to_string(state.attached) + " out of range");
  }
  if (!finite(state.last_clear)) fail("last clear position is not finite");
  for (const CutLink& c : state.pending_repairs) {
    if (c.a < 0 || c.a >= n || c.b < 0 || c.b >= n || !finite(c.spot) ||
        !(std::isfinite(c.radius) && c.radius >= 0.0)) {
      fail("invalid cut link");
    }
  }
  for (std::size_t k = 0; k < state.cut_links.size(); ++k) {
    const CutRecord& c = state.cut_links[k];
    if (c.a < 0 || c.b >= n || c.a >= c.b || c.times < 1) fail("invalid cut link record");
    for (std::size_t l = 0; l < k; ++l) {
      if (state.cut_links[l].a == c.a && state.cut_links[l].b == c.b) {
        fail("cut link record " + std::to_string(c.a) + "-" + std::to_string(c.b) + " twice");
      }
    }
  }
  nodes_.clear();
  positions_.clear();
  buckets_.clear();
  for (const RouteNode& node : state.nodes) add_node(node.position);
  for (std::size_t k = 0; k < state.nodes.size(); ++k) nodes_[k].links = state.nodes[k].links;
  edge_count_ = links / 2;
  attached_ = state.attached;
  last_clear_ = state.last_clear;
  pending_repair_ = std::move(state.pending_repairs);
  cut_links_ = std::move(state.cut_links);
}

std::vector<RouteEdge> RouteGraph::edges() const {
  std::vector<RouteEdge> out;
  out.reserve(edge_count_);
  for (std::size_t a = 0; a < nodes_.size(); ++a) {
    for (const int b : nodes_[a].links) {
      if (static_cast<std::size_t>(b) > a) out.push_back({static_cast<int>(a), b});
    }
  }
  return out;
}

RouteGraph::ShortestPaths RouteGraph::shortest_paths(std::span<const int> sources,
                                                     std::span<const double> source_cost) const {
  return shortest_paths_with_cut_links(sources, source_cost, 0.0, 0);
}

RouteGraph::ShortestPaths RouteGraph::shortest_paths_with_cut_links(
    std::span<const int> sources, std::span<const double> source_cost, double penalty_m,
    int max_cuts) const {
  if (sources.size() != source_cost.size()) {
    throw std::invalid_argument("RouteGraph::shortest_paths: one cost per source");
  }
  // The cut links still allowed, as extra adjacency (there are few: one per blocked spot).
  std::unordered_map<int, std::vector<std::pair<int, double>>> extra;
  for (const CutRecord& c : cut_links_) {
    if (c.times >= max_cuts || linked(c.a, c.b)) continue;
    const double w = distance(nodes_[c.a].position, nodes_[c.b].position) + penalty_m * c.times;
    extra[c.a].push_back({c.b, w});
    extra[c.b].push_back({c.a, w});
  }
  ShortestPaths sp;
  sp.dist.assign(nodes_.size(), std::numeric_limits<double>::infinity());
  sp.predecessor.assign(nodes_.size(), -1);
  using Entry = std::pair<double, int>;  // (distance, node): ties to the lower id
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const int s = sources[k];
    if (s < 0 || static_cast<std::size_t>(s) >= nodes_.size()) continue;
    if (source_cost[k] < sp.dist[s]) {
      sp.dist[s] = source_cost[k];
      open.push({source_cost[k], s});
    }
  }
  while (!open.empty()) {
    // Copies, not a structured binding: clang 14 (the fuzz build's) cannot capture a binding.
    const double d = open.top().first;
    const auto n = open.top().second;
    open.pop();
    if (d > sp.dist[n]) continue;
    auto relax = [&](int m, double w) {
      const double nd = d + w;
      if (nd < sp.dist[m]) {
        sp.dist[m] = nd;
        sp.predecessor[m] = n;
        open.push({nd, m});
      }
    };
    for (const int m : nodes_[n].links) relax(m, distance(nodes_[n].position, nodes_[m].position));
    if (extra.empty()) continue;
    if (const auto it = extra.find(n); it != extra.end()) {
      for (const auto& [m, w] : it->second) relax(m, w);
    }
  }
  return sp;
}

std::vector<int> RouteGraph::route_to(const ShortestPaths& sp, int target) {
  std::vector<int> route;
  if (target < 0 || static_cast<std::size_t>(target) >= sp.dist.size() ||
      !std::isfinite(sp.dist[target])) {
    return route;
  }
  for (int n = target; n >= 0; n = sp.predecessor[n]) route.push_back(n);
  std::reverse(route.begin(), route.end());
  return route;
}

}  // namespace burrow::explore
