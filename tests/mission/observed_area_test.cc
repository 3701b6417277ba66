// ObservedArea against a std::set of the same cells, and its JSON form.
#include "burrow/mission/observed_area.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::mission {
namespace {

using CellSet = std::set<std::pair<std::int32_t, std::int32_t>>;

// Cells around the origin (negative indices and tile borders included) and far from it.
ObservedArea random_area(std::uint32_t seed, CellSet& reference) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int32_t> near(-150, 150);
  std::uniform_int_distribution<std::int32_t> far(-(1 << 24), 1 << 24);
  ObservedArea area;
  for (int k = 0; k < 20000; ++k) {
    const bool is_far = k % 50 == 0;
    const std::int32_t i = is_far ? far(rng) : near(rng);
    const std::int32_t j = is_far ? far(rng) : near(rng);
    area.mark({i, j});
    reference.insert({i, j});
  }
  return area;
}

TEST(ObservedArea, HoldsExactlyTheMarkedCells) {
  CellSet reference;
  const ObservedArea area = random_area(7, reference);
  EXPECT_EQ(area.cells(), reference.size());
  for (std::int32_t i = -160; i <= 160; ++i) {
    for (std::int32_t j = -160; j <= 160; ++j) {
      ASSERT_EQ(area.contains({i, j}), reference.count({i, j}) == 1) << i << " " << j;
    }
  }
  for (const auto& [i, j] : reference) EXPECT_TRUE(area.contains({i, j}));
  // The extremes of the index range are cells like any other.
  ObservedArea edges;
  const std::int32_t lo = std::numeric_limits<std::int32_t>::min();
  const std::int32_t hi = std::numeric_limits<std::int32_t>::max();
  for (const map::CellIndex c : {map::CellIndex{lo, lo}, map::CellIndex{hi, hi},
                                 map::CellIndex{lo, hi}, map::CellIndex{-1, -1}}) {
    edges.mark(c);
    edges.mark(c);
  }
  EXPECT_EQ(edges.cells(), 4u);
  EXPECT_TRUE(edges.contains({lo, hi}));
  EXPECT_FALSE(edges.contains({hi, lo}));
  EXPECT_FALSE(edges.contains({0, 0}));
}

TEST(ObservedArea, RoundTripsThroughJsonText) {
  CellSet reference;
  const ObservedArea area = random_area(11, reference);
  const nlohmann::json j = nlohmann::json::parse(area.to_json().dump());
  const ObservedArea back = ObservedArea::from_json(j);
  EXPECT_EQ(back, area);
  EXPECT_EQ(back.cells(), reference.size());
  for (const auto& [i, j2] : reference) EXPECT_TRUE(back.contains({i, j2}));
  // The text does not depend on the order the cells came in.
  ObservedArea reversed;
  for (auto it = reference.rbegin(); it != reference.rend(); ++it) {
    reversed.mark({it->first, it->second});
  }
  EXPECT_EQ(reversed.to_json().dump(), area.to_json().dump());
  EXPECT_EQ(ObservedArea::from_json(ObservedArea{}.to_json()).cells(), 0u);
}

TEST(ObservedArea, MalformedJsonIsNamed) {
  ObservedArea one;
  one.mark({3, -70});
  const nlohmann::json good = one.to_json();
  auto expect_error = [](const nlohmann::json& j, const std::string& part) {
    try {
      (void)ObservedArea::from_json(j);
      ADD_FAILURE() << "accepted " << j.dump().substr(0, 80);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error(nlohmann::json::array(), "tile_cells");
  nlohmann::json j = good;
  j["tile_cells"] = 32;
  expect_error(j, "tile_cells");
  j = good;
  j["tiles"][0][2] = std::string(1024, 'g');
  expect_error(j, "hex");
  j = good;
  j["tiles"][0][2] = "00";
  expect_error(j, "1024");
  j = good;
  j["tiles"].push_back(good["tiles"][0]);
  expect_error(j, "twice");
  j = good;
  j["tiles"][0][0] = std::int64_t{1} << 40;
  expect_error(j, "range");
  j = good;
  j["tiles"][0] = nlohmann::json::array({1, 2});
  expect_error(j, "[ti, tj");
}

}  // namespace
}  // namespace burrow::mission
