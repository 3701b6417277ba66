// The node's elevation tiles (MappingBackend::take_changed_tiles, all_tiles): what one cloud
// changes is bounded by the cloud, not by the map, and a subscriber that starts from a snapshot
// and replaces each tile it receives holds the map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "burrow/ros/mapping_backend.h"
#include "floor_cloud.h"

namespace burrow::ros {
namespace {

using TileMap = std::map<std::pair<std::int32_t, std::int32_t>, std::vector<ElevationCell>>;

void receive(TileMap& m, const std::vector<ElevationTile>& tiles) {
  for (const ElevationTile& t : tiles) m[{t.ti, t.tj}] = t.cells;
}

bool same(const TileMap& a, const std::vector<ElevationTile>& b) {
  if (a.size() != b.size()) return false;
  for (const ElevationTile& t : b) {
    const auto it = a.find({t.ti, t.tj});
    if (it == a.end() || it->second.size() != t.cells.size()) return false;
    for (std::size_t k = 0; k < t.cells.size(); ++k) {
      const ElevationCell &x = it->second[k], &y = t.cells[k];
      if (x.x != y.x || x.y != y.y || x.height != y.height || x.variance != y.variance) {
        return false;
      }
    }
  }
  return true;
}

TEST(ElevationTiles, WhatACloudChangesIsBoundedByTheCloudNotTheMap) {
  NodeParams params;
  auto backend = make_mapping_backend(params);
  std::vector<std::size_t> cells_per_take;
  std::vector<std::size_t> known;
  // 100 m of corridor, one cloud every 0.5 m.
  for (int k = 0; k < 200; ++k) {
    backend->integrate(floor_cloud(0.5 * k, 0.1 * k));
    std::size_t cells = 0;
    for (const ElevationTile& t : backend->take_changed_tiles()) {
      EXPECT_FALSE(t.cells.empty());
      EXPECT_LE(t.cells.size(), std::size_t{kElevationTileCells * kElevationTileCells});
      cells += t.cells.size();
    }
    cells_per_take.push_back(cells);
    known.push_back(backend->known_cells());
  }
  ASSERT_GT(known.back(), 8 * known[19]);
  const std::size_t first = *std::max_element(cells_per_take.begin(), cells_per_take.begin() + 20);
  const std::size_t last = *std::max_element(cells_per_take.end() - 20, cells_per_take.end());
  EXPECT_GT(first, 0u);
  // Flat: the last clouds change no more than the first ones did, the map eight times larger.
  EXPECT_LE(last, first) << "first " << first << ", last " << last;
  // Nothing written since the last take: nothing to publish.
  EXPECT_TRUE(backend->take_changed_tiles().empty());
}

TEST(ElevationTiles, ASnapshotAndTheTilesAfterItGiveTheMap) {
  NodeParams params;
  auto backend = make_mapping_backend(params);
  // Round the origin: tiles of negative index too.
  for (int k = 0; k < 20; ++k) backend->integrate(floor_cloud(-5.0 + 0.5 * k, 0.1 * k, -3.0));
  TileMap subscriber;
  receive(subscriber, backend->all_tiles());
  backend->take_changed_tiles();  // what the snapshot holds already
  bool negative = false;
  for (const auto& [id, cells] : subscriber) negative = negative || id.first < 0 || id.second < 0;
  EXPECT_TRUE(negative);
  for (int k = 0; k < 40; ++k) {
    backend->integrate(floor_cloud(5.0 - 0.25 * k, 2.0 + 0.1 * k, -2.5 + 0.1 * k));
    if (k % 3 == 0) receive(subscriber, backend->take_changed_tiles());
  }
  receive(subscriber, backend->take_changed_tiles());
  const std::vector<ElevationTile> all = backend->all_tiles();
  EXPECT_TRUE(same(subscriber, all));
  std::size_t cells = 0;
  for (const ElevationTile& t : all) {
    cells += t.cells.size();
    // Every cell lies in its tile.
    const double side = kElevationTileCells * params.resolution;
    for (const ElevationCell& c : t.cells) {
      EXPECT_GE(c.x, t.ti * side - 1e-3);
      EXPECT_LT(c.x, (t.ti + 1) * side + 1e-3);
      EXPECT_GE(c.y, t.tj * side - 1e-3);
      EXPECT_LT(c.y, (t.tj + 1) * side + 1e-3);
    }
  }
  EXPECT_EQ(cells, backend->known_cells());
}

}  // namespace
}  // namespace burrow::ros
