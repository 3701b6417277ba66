#include "burrow/explore/frontier_memory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::explore {

void FrontierMemory::update(const map::CellBox& window,
                            std::span<const terrain::FrontierCluster> clusters,
                            const map::MapGeometry& geometry, int anchor_node,
                            std::span<const map::Point2> node_positions, double time_s) {
  std::vector<RememberedFrontier> next;
  std::vector<RememberedFrontier> replaced;
  next.reserve(frontiers_.size() + clusters.size());
  // Moved, not copied: the entries outside the window are most of the memory on a long mission,
  // and each holds its cluster's cells.
  for (RememberedFrontier& f : frontiers_) {
    if (window.contains(f.cell)) {
      replaced.push_back(std::move(f));
    } else {
      f.live = false;
      next.push_back(std::move(f));
    }
  }
  auto node_distance = [&](int node, map::Point2 p) {
    if (node < 0 || static_cast<std::size_t>(node) >= node_positions.size()) {
      return std::numeric_limits<double>::infinity();
    }
    return distance(node_positions[node], p);
  };
  std::vector<char> used(replaced.size(), 0);
  for (const terrain::FrontierCluster& c : clusters) {
    RememberedFrontier f;
    f.cell = c.representative;
    f.cells = c.cells;
    f.position = geometry.centre_of(c.representative);
    f.anchor = anchor_node;
    f.first_seen_s = f.last_seen_s = time_s;
    f.live = true;
    // Continue the nearest unclaimed entry within the merge distance (clusters in their order,
    // so the result does not depend on anything but the inputs).
    // Squared distances: this runs for every cluster against every entry in the window, each
    // cloud, and a square root per pair was most of its time.
    std::size_t match = replaced.size();
    double best = merge_distance_m_ * merge_distance_m_;
    for (std::size_t k = 0; k < replaced.size(); ++k) {
      if (used[k]) continue;
      const double dx = replaced[k].position.x - f.position.x;
      const double dy = replaced[k].position.y - f.position.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 <= best) {
        best = d2;
        match = k;
      }
    }
    if (match < replaced.size()) {
      used[match] = 1;
      const RememberedFrontier& old = replaced[match];
      f.id = old.id;
      f.first_seen_s = old.first_seen_s;
      if (node_distance(old.anchor, f.position) < node_distance(anchor_node, f.position)) {
        f.anchor = old.anchor;
      }
    } else {
      f.id = next_id_++;
    }
    next.push_back(std::move(f));
  }
  std::sort(next.begin(), next.end(),
            [](const RememberedFrontier& a, const RememberedFrontier& b) { return a.id < b.id; });
  frontiers_ = std::move(next);
}

bool FrontierMemory::remove(int id) {
  const auto it = std::find_if(frontiers_.begin(), frontiers_.end(),
                               [id](const RememberedFrontier& f) { return f.id == id; });
  if (it == frontiers_.end()) return false;
  frontiers_.erase(it);
  return true;
}

const RememberedFrontier* FrontierMemory::find(int id) const {
  const auto it =
      std::lower_bound(frontiers_.begin(), frontiers_.end(), id,
                       [](const RememberedFrontier& f, int value) { return f.id < value; });
  return it != frontiers_.end() && it->id == id ? &*it : nullptr;
}

void FrontierMemory::restore(std::vector<RememberedFrontier> frontiers, int next_id) {
  for (std::size_t k = 0; k < frontiers.size(); ++k) {
    const RememberedFrontier& f = frontiers[k];
    if (f.id < 0 || f.id >= next_id || (k > 0 && frontiers[k - 1].id >= f.id) ||
        !std::isfinite(f.position.x) || !std::isfinite(f.position.y) || f.cells.empty()) {
      throw std::invalid_argument("FrontierMemory::restore: invalid entry " + std::to_string(k));
    }
  }
  frontiers_ = std::move(frontiers);
  next_id_ = next_id;
}

void SpotList::restore(std::vector<map::Point2> spots, std::vector<int> counts) {
  if (spots.size() != counts.size()) {
    throw std::invalid_argument("SpotList::restore: one count per spot");
  }
  for (std::size_t k = 0; k < spots.size(); ++k) {
    if (counts[k] < 1 || !std::isfinite(spots[k].x) || !std::isfinite(spots[k].y)) {
      throw std::invalid_argument("SpotList::restore: invalid spot " + std::to_string(k));
    }
  }
  spots_ = std::move(spots);
  counts_ = std::move(counts);
}

int SpotList::add(map::Point2 p) {
  for (std::size_t k = 0; k < spots_.size(); ++k) {
    if (distance(spots_[k], p) <= radius_m_) return ++counts_[k];
  }
  spots_.push_back(p);
  counts_.push_back(1);
  return 1;
}

int SpotList::count_near(map::Point2 p) const {
  int best = 0;
  for (std::size_t k = 0; k < spots_.size(); ++k) {
    if (distance(spots_[k], p) <= radius_m_) best = std::max(best, counts_[k]);
  }
  return best;
}

}  // namespace burrow::explore
