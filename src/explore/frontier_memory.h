#pragma once

// The frontier clusters the robot has left behind. Inside the window the current terrain run is
// the truth: after each run the remembered frontiers in the window are replaced by the clusters
// of that run (so one that was explored in the meantime, or is no longer a frontier, disappears
// as soon as it comes back into the window), and those outside the window are kept as they were
// last seen.

#include <cstddef>
#include <span>
#include <vector>

#include "burrow/map/geometry.h"
#include "burrow/terrain/frontiers.h"

namespace burrow::explore {

struct RememberedFrontier {
  int id = 0;            ///< unique over the mission, kept while the frontier is seen again
  map::Point2 position;  ///< the representative's cell centre
  map::CellIndex cell;   ///< the representative
  std::vector<map::CellIndex> cells;  ///< the cluster's frontier cells when last seen
  int anchor = -1;                    ///< route node it was seen from that lies nearest to it
  double first_seen_s = 0.0;
  double last_seen_s = 0.0;
  bool live = false;  ///< a cluster of the latest terrain run (inside the window)

  friend bool operator==(const RememberedFrontier&, const RememberedFrontier&) = default;
};

class FrontierMemory {
 public:
  explicit FrontierMemory(double merge_distance_m = 1.0) : merge_distance_m_(merge_distance_m) {}

  /// After a terrain run whose results are exact over `window` (the interior of the robot
  /// window): entries inside it are replaced by `clusters`; a cluster
  /// within the merge distance of a replaced entry continues it (id, first sighting, and the
  /// anchor: the one of `anchor_node` and the old anchor that lies nearer to the frontier).
  /// `node_positions` are the route graph's node positions.
  void update(const map::CellBox& window, std::span<const terrain::FrontierCluster> clusters,
              const map::MapGeometry& geometry, int anchor_node,
              std::span<const map::Point2> node_positions, double time_s);

  /// Forgets a frontier (proved unreachable); false if no entry has this id.
  bool remove(int id);
  /// Forgets every entry for which pred(entry) holds; returns how many.
  template <class Pred>
  std::size_t remove_if(Pred&& pred) {
    const std::size_t before = frontiers_.size();
    std::erase_if(frontiers_, pred);
    return before - frontiers_.size();
  }

  const std::vector<RememberedFrontier>& frontiers() const { return frontiers_; }
  const RememberedFrontier* find(int id) const;
  /// The id the next new frontier gets.
  int next_id() const { return next_id_; }
  /// Replaces the entries (a resumed mission). Throws std::invalid_argument, changing nothing,
  /// unless ids ascend strictly below next_id, positions are finite and every entry has cells.
  void restore(std::vector<RememberedFrontier> frontiers, int next_id);

 private:
  double merge_distance_m_;
  int next_id_ = 0;
  std::vector<RememberedFrontier> frontiers_;  ///< by id, ascending
};

/// Places near which frontiers are no longer goals: spots where completed paths to goals kept
/// ending without clearing the frontier, and frontiers proved unreachable.
class SpotList {
 public:
  explicit SpotList(double radius_m) : radius_m_(radius_m) {}
  /// Records a visit of p, merged into a spot within the radius; returns its visit count.
  int add(map::Point2 p);
  /// The largest visit count of a spot within the radius of p (0 if none).
  int count_near(map::Point2 p) const;
  std::span<const map::Point2> spots() const { return spots_; }
  std::span<const int> counts() const { return counts_; }
  /// Replaces the spots (a resumed mission). Throws std::invalid_argument, changing nothing,
  /// unless there is one count of at least 1 per spot and positions are finite.
  void restore(std::vector<map::Point2> spots, std::vector<int> counts);
  void clear() {
    spots_.clear();
    counts_.clear();
  }

 private:
  double radius_m_;
  std::vector<map::Point2> spots_;
  std::vector<int> counts_;
};

}  // namespace burrow::explore
