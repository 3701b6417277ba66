#include "burrow/mission/observed_area.h"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "burrow/report/outputs.h"

namespace burrow::mission {

namespace {

// Floor division by the tile size (arithmetic shift), and the cell's place within its tile.
std::int32_t tile_of(std::int32_t v, int shift) {
  return v >> shift;
}
std::int32_t within(std::int32_t v, std::int32_t size) {
  return v & (size - 1);
}

}  // namespace

std::uint64_t ObservedArea::key_of(std::int32_t ti, std::int32_t tj) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ti)) << 32) |
         static_cast<std::uint32_t>(tj);
}

void ObservedArea::mark(map::CellIndex c) {
  Tile& tile = tiles_[key_of(tile_of(c.i, kTileShift), tile_of(c.j, kTileShift))];
  std::uint64_t& row = tile[static_cast<std::size_t>(within(c.i, kTileCells))];
  const std::uint64_t bit = std::uint64_t{1} << within(c.j, kTileCells);
  if ((row & bit) == 0) {
    row |= bit;
    ++cells_;
  }
}

bool ObservedArea::contains(map::CellIndex c) const {
  const auto it = tiles_.find(key_of(tile_of(c.i, kTileShift), tile_of(c.j, kTileShift)));
  if (it == tiles_.end()) return false;
  const std::uint64_t row = it->second[static_cast<std::size_t>(within(c.i, kTileCells))];
  return ((row >> within(c.j, kTileCells)) & 1U) != 0;
}

nlohmann::json ObservedArea::to_json() const {
  std::vector<std::tuple<std::int32_t, std::int32_t, const Tile*>> sorted;
  sorted.reserve(tiles_.size());
  for (const auto& [key, tile] : tiles_) {
    sorted.emplace_back(static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32)),
                        static_cast<std::int32_t>(static_cast<std::uint32_t>(key)), &tile);
  }
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a)) < std::tie(std::get<0>(b), std::get<1>(b));
  });
  nlohmann::json tiles = nlohmann::json::array();
  for (const auto& [ti, tj, tile] : sorted) {
    std::string hex;
    hex.reserve(kTileCells * 16);
    for (const std::uint64_t row : *tile) hex += report::hex64(row);
    tiles.push_back({ti, tj, std::move(hex)});
  }
  return {{"tile_cells", kTileCells}, {"tiles", std::move(tiles)}};
}

ObservedArea ObservedArea::from_json(const nlohmann::json& j) {
  auto fail = [](const std::string& why) { return std::invalid_argument("observed area: " + why); };
  if (!j.is_object() || !j.contains("tile_cells") || !j.contains("tiles")) {
    throw fail("expected an object with 'tile_cells' and 'tiles'");
  }
  if (!j["tile_cells"].is_number_integer() || j["tile_cells"].get<std::int64_t>() != kTileCells) {
    throw fail("'tile_cells' must be " + std::to_string(kTileCells));
  }
  if (!j["tiles"].is_array()) throw fail("'tiles' must be an array");
  ObservedArea area;
  for (const nlohmann::json& t : j["tiles"]) {
    if (!t.is_array() || t.size() != 3 || !t[0].is_number_integer() || !t[1].is_number_integer() ||
        !t[2].is_string()) {
      throw fail("each tile must be [ti, tj, \"hex\"]");
    }
    const std::int64_t ti = t[0].get<std::int64_t>();
    const std::int64_t tj = t[1].get<std::int64_t>();
    const std::int64_t limit = std::int64_t{1} << (31 - kTileShift);
    if (ti < -limit || ti >= limit || tj < -limit || tj >= limit) {
      throw fail("tile index out of range");
    }
    const std::string& hex = t[2].get_ref<const std::string&>();
    if (hex.size() != static_cast<std::size_t>(kTileCells) * 16) {
      throw fail("a tile must have " + std::to_string(kTileCells * 16) + " hex digits");
    }
    const std::uint64_t key = key_of(static_cast<std::int32_t>(ti), static_cast<std::int32_t>(tj));
    if (area.tiles_.count(key) != 0) throw fail("a tile is listed twice");
    Tile tile{};
    std::size_t bits = 0;
    for (std::size_t r = 0; r < tile.size(); ++r) {
      std::uint64_t row = 0;
      for (std::size_t k = 0; k < 16; ++k) {
        const char ch = hex[r * 16 + k];
        std::uint64_t v = 0;
        if (ch >= '0' && ch <= '9') {
          v = static_cast<std::uint64_t>(ch - '0');
        } else if (ch >= 'a' && ch <= 'f') {
          v = static_cast<std::uint64_t>(ch - 'a' + 10);
        } else {
          throw fail("a tile's bitmap must be lowercase hex digits");
        }
        row = (row << 4) | v;
      }
      tile[r] = row;
      bits += static_cast<std::size_t>(std::popcount(row));
    }
    if (bits == 0) continue;  // an empty tile adds nothing
    area.tiles_.emplace(key, tile);
    area.cells_ += bits;
  }
  return area;
}

}  // namespace burrow::mission
