#pragma once

// A coarse graph of places the robot has been, for travelling back to frontiers left behind:
// nodes about every route_node_spacing_m along the driven trajectory, edges between consecutive
// nodes (the robot drove there) and junction links to nearby nodes whose straight line is known
// to be traversable. Edges are straight segments the path follower can drive; their weight is
// their length.
//
// Where the map has a wall where the robot stands (drift smears walls onto the floor it drives
// on, so no line to it can be checked), nodes are laid no closer than the minimum separation to
// the attached one; without that a node would be laid every scan there
// (RouteGraph.DrivingOnAMappedWallLaysNodesTheSeparationApart, tests/explore/memory_test.cc).
// Nodes are kept in buckets of the link radius, so the per-scan queries look at the nodes around
// the robot only.

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "burrow/map/geometry.h"
#include "burrow/terrain/layers.h"

namespace burrow::explore {

struct RouteNode {
  map::Point2 position;
  std::vector<int> links;  ///< neighbour node ids, ascending

  friend bool operator==(const RouteNode&, const RouteNode&) = default;
};

struct RouteEdge {
  int a = 0;
  int b = 0;
};

struct RouteGraphConfig {
  double node_spacing_m = 1.5;
  double link_radius_m = 3.0;
  double min_separation_m = 0.75;  ///< at most node_spacing_m; 0: the rule is off
};

class RouteGraph {
 public:
  /// Throws std::invalid_argument unless 0 < node_spacing, 0 <= min_separation <= node_spacing
  /// and 0 <= link_radius (all finite).
  explicit RouteGraph(const RouteGraphConfig& config = {});

  /// The robot is at `robot` (map frame); `layers` are the terrain layers of its window, used to
  /// check straight lines. Lays a node when the robot has left the attached node's neighbourhood
  /// (farther than the spacing, or the straight line back to it is no longer passable) and links
  /// it; attaches to an existing node when the robot comes back to one. Standing where the map
  /// shows a wall (equation (3), not growing), it lays none within the minimum separation of the
  /// attached node.
  void update(map::Point2 robot, const terrain::TerrainLayers& layers,
              const map::MapGeometry& geometry);

  const std::vector<RouteNode>& nodes() const { return nodes_; }
  /// nodes()[n].position for every n, contiguous (what FrontierMemory::update takes).
  std::span<const map::Point2> positions() const { return positions_; }
  std::size_t edge_count() const { return edge_count_; }
  std::vector<RouteEdge> edges() const;  ///< each once, a < b
  /// The node the robot was last attached to (-1 before the first update).
  int attached() const { return attached_; }
  bool empty() const { return nodes_.empty(); }

  /// Shortest distances over the graph from several sources at once: dist[n] starts at
  /// source_cost[k] for node sources[k]. Unreached nodes keep +inf and predecessor -1; the
  /// predecessor of a source is -1.
  struct ShortestPaths {
    std::vector<double> dist;
    std::vector<int> predecessor;
  };
  ShortestPaths shortest_paths(std::span<const int> sources,
                               std::span<const double> source_cost) const;
  /// The same over the links and, as a last resort, the links cut at blocked spots: a cut link
  /// cut fewer than `max_cuts` times is relaxed with its length plus `penalty_m` per cut. A cut
  /// may have been the drift of a moment, not the way (the robot drove that link once), and
  /// without it a graph split at one spot ends the mission with every frontier beyond the spot
  /// unreachable (RouteGraph.CutLinksAreALastResortWithAPenaltyUntilCutMaxTimes,
  /// tests/explore/memory_test.cc).
  ShortestPaths shortest_paths_with_cut_links(std::span<const int> sources,
                                              std::span<const double> source_cost, double penalty_m,
                                              int max_cuts) const;
  /// Whether the link a-b is one of the graph's links (not cut, or linked again since).
  bool linked(int a, int b) const;

  /// Node ids from a source to `target` along the predecessors (empty when unreached).
  static std::vector<int> route_to(const ShortestPaths& sp, int target);

  /// The node nearest to p (ties to the lower id), -1 for an empty graph.
  int nearest(map::Point2 p) const;
  /// nearest(p) if it lies within `radius` of p, else -1. Looks only at the buckets the disc
  /// touches.
  int nearest_within(map::Point2 p, double radius) const;

  /// Removes every link whose segment passes within `radius` of p (the robot found the way there
  /// blocked). Returns how many. The nodes that lost a link wait for repair_links. Every link cut
  /// is recorded with how many times it was cut (cut_links()), counting a cut link passing
  /// within `radius` of a later blocked spot again.
  std::size_t cut_links_near(map::Point2 p, double radius);
  /// Joins each link cut by cut_links_near again beside the blocked spot, once both its ends lie
  /// in `layers` (which then show the spot untraversable): through a new node at the spot's side,
  /// the nearest point on the perpendicular through the spot (at most the link radius away) from
  /// which the straight lines to both ends lie on planning nodes (segment_on_nodes). A corridor
  /// whose chain of nodes was cut at a blocked spot is so joined again where there is room beside
  /// the spot; where there is none the graph stays split. Returns how many links were added.
  std::size_t repair_links(const terrain::TerrainLayers& layers, const map::MapGeometry& geometry);
  std::size_t pending_repairs() const { return pending_repair_.size(); }

  /// A link cut at blocked spots, and how many times.
  struct CutRecord {
    int a = 0, b = 0;  ///< a < b
    int times = 1;
    friend bool operator==(const CutRecord&, const CutRecord&) = default;
  };
  const std::vector<CutRecord>& cut_links() const { return cut_links_; }
  /// Counts every cut link as cut once (its first cut), so that a link given up at max_cuts is
  /// tried again as a last resort.
  void forgive_cuts() {
    for (CutRecord& c : cut_links_) c.times = 1;
  }

  /// A link cut at a blocked spot, waiting for repair_links.
  struct CutLink {
    int a = 0, b = 0;
    map::Point2 spot;
    double radius = 0.0;
    friend bool operator==(const CutLink&, const CutLink&) = default;
  };
  /// Everything the graph holds, to save and restore it (a resumed mission).
  struct State {
    std::vector<RouteNode> nodes;
    int attached = -1;
    map::Point2 last_clear;
    std::vector<CutLink> pending_repairs;
    std::vector<CutRecord> cut_links;
    friend bool operator==(const State&, const State&) = default;
  };
  State state() const;
  /// Replaces the graph by `state` (the configuration stays). Throws std::invalid_argument, and
  /// leaves the graph as it was, unless the state is one a graph can be in: finite positions;
  /// links in range, ascending, without self-links and symmetric; attached a node (-1 only for
  /// no nodes); cut links between nodes (records: a < b, cut at least once, each pair once).
  void restore(State state);

 private:
  int add_node(map::Point2 p);
  void link(int a, int b);
  std::int64_t bucket_key(std::int64_t bx, std::int64_t by) const;
  std::int64_t bucket_coordinate(double v) const;
  /// f(node id) for every node within `radius` of p, in no particular order.
  template <class F>
  void for_each_within(map::Point2 p, double radius, F&& f) const;

  RouteGraphConfig config_;
  std::vector<CutLink> pending_repair_;  ///< in the order they were cut
  std::vector<CutRecord> cut_links_;     ///< in the order first cut
  std::vector<RouteNode> nodes_;
  std::vector<map::Point2> positions_;
  double bucket_size_m_ = 1.0;
  std::unordered_map<std::int64_t, std::vector<int>> buckets_;  ///< node ids, ascending
  std::size_t edge_count_ = 0;
  int attached_ = -1;
  /// The last robot position from which the straight line to the attached node was passable:
  /// a node laid there is linked by a segment known to be drivable.
  map::Point2 last_clear_{};
};

}  // namespace burrow::explore
