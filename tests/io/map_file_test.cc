#include "burrow/io/map_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <xxhash.h>

#include <bit>
#include <csignal>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "temp_dir.h"

namespace burrow::io {
namespace {

using map::Cell;
using map::CellBox;
using map::CellIndex;
using testing::read_bytes;
using testing::TempDir;
using testing::write_bytes;

constexpr double kResolution = 0.075;

// A tunnel-like map: a few random walks of blobs, many cells at negative indices, tiles partly
// filled, plus isolated far-away cells.
std::vector<std::pair<CellIndex, Cell>> random_cells(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> step(-3, 3), blob(-4, 4);
  std::uniform_real_distribution<float> h(-3.0f, 5.0f), v(1e-5f, 0.5f);
  std::vector<std::pair<CellIndex, Cell>> out;
  for (int walk = 0; walk < 3; ++walk) {
    CellIndex c{walk * -70, walk * 45 - 30};
    for (int k = 0; k < 120; ++k) {
      c = {c.i + step(rng), c.j + step(rng)};
      for (int b = 0; b < 6; ++b)
        out.push_back({{c.i + blob(rng), c.j + blob(rng)}, {h(rng), v(rng)}});
    }
  }
  out.push_back({{-1000, 333}, {1.25f, 0.0f}});  // variance 0 is storable
  out.push_back({{7, -901}, {-0.5f, 1e-3f}});
  return out;
}

template <class S>
S make_storage() {
  return S(map::MapGeometry(kResolution));
}

template <class S>
void fill(S& s, const std::vector<std::pair<CellIndex, Cell>>& cells) {
  for (const auto& [c, v] : cells) s.set(c, v);
}

// Brute-force reference: the cells by index.
template <class S>
std::map<CellIndex, Cell> cells_of(const S& s) {
  std::map<CellIndex, Cell> out;
  s.for_each_known([&](CellIndex c, const Cell& v) { out[c] = v; });
  return out;
}

bool same_bits(const std::map<CellIndex, Cell>& a, const std::map<CellIndex, Cell>& b) {
  if (a.size() != b.size()) return false;
  for (auto x = a.begin(), y = b.begin(); x != a.end(); ++x, ++y) {
    if (x->first != y->first ||
        std::bit_cast<std::uint32_t>(x->second.height) !=
            std::bit_cast<std::uint32_t>(y->second.height) ||
        std::bit_cast<std::uint32_t>(x->second.variance) !=
            std::bit_cast<std::uint32_t>(y->second.variance)) {
      return false;
    }
  }
  return true;
}

// --- the bytes, built by hand from the documented layout ------------------------------------

void put_u32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xff);
}
void put_u64(std::string& s, std::uint64_t v) {
  put_u32(s, static_cast<std::uint32_t>(v));
  put_u32(s, static_cast<std::uint32_t>(v >> 32));
}
void put_f32(std::string& s, float v) {
  put_u32(s, std::bit_cast<std::uint32_t>(v));
}
void set_u32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s[at + k] = static_cast<char>((v >> (8 * k)) & 0xff);
}
void set_u64(std::string& s, std::size_t at, std::uint64_t v) {
  set_u32(s, at, static_cast<std::uint32_t>(v));
  set_u32(s, at + 4, static_cast<std::uint32_t>(v >> 32));
}

// Replaces the last 8 bytes with the checksum of the rest: a file edited by hand that still
// passes the checksum, to reach the checks behind it.
std::string sealed(std::string s) {
  const std::uint64_t sum = XXH3_64bits(s.data(), s.size() - 8);
  set_u64(s, s.size() - 8, sum);
  return s;
}

struct HandTile {
  std::int32_t ti, tj;
  std::vector<std::pair<int, Cell>> cells;  // (bit, value), bits increasing
};

std::string header(double resolution, std::uint64_t cells, std::uint64_t tiles, std::int32_t min_i,
                   std::int32_t min_j, std::int32_t max_i, std::int32_t max_j,
                   std::uint32_t version = 1) {
  std::string s(
      "\x89"
      "BURROW\n",
      8);
  put_u32(s, 0x01020304);
  put_u32(s, version);
  put_u64(s, std::bit_cast<std::uint64_t>(resolution));
  put_u64(s, cells);
  put_u64(s, tiles);
  put_u32(s, static_cast<std::uint32_t>(min_i));
  put_u32(s, static_cast<std::uint32_t>(min_j));
  put_u32(s, static_cast<std::uint32_t>(max_i));
  put_u32(s, static_cast<std::uint32_t>(max_j));
  put_u32(s, 8);
  put_u32(s, 0);
  return s;
}

std::string hand_file(const std::string& head, const std::vector<HandTile>& tiles) {
  std::string s = head;
  for (const HandTile& t : tiles) {
    put_u32(s, static_cast<std::uint32_t>(t.ti));
    put_u32(s, static_cast<std::uint32_t>(t.tj));
    std::uint64_t mask = 0;
    for (const auto& [bit, v] : t.cells) mask |= std::uint64_t{1} << bit;
    put_u64(s, mask);
    for (const auto& [bit, v] : t.cells) put_f32(s, v.height);
    for (const auto& [bit, v] : t.cells) put_f32(s, v.variance);
  }
  s.append(8, '\0');
  return sealed(s);
}

// Three cells: (0, 0) and (1, 2) in tile (0, 0), (-1, -9) in tile (-1, -2).
std::string three_cell_file() {
  return hand_file(header(kResolution, 3, 2, -1, -9, 1, 2),
                   {{-1, -2, {{7 * 8 + 7, {-2.5f, 0.25f}}}},
                    {0, 0, {{0, {1.0f, 0.5f}}, {1 * 8 + 2, {2.0f, 0.125f}}}}});
}

// The FormatError message load_map_into gives, or "" when the file loads.
std::string load_error(const std::filesystem::path& p) {
  map::DenseGrid g(map::MapGeometry{kResolution});
  try {
    load_map_into(p, g);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

// --- round trips on every storage ------------------------------------------------------------

template <class S>
class MapFileRoundTrip : public ::testing::Test {};
using Storages =
    ::testing::Types<map::DenseGrid, map::Quadtree, map::CachedQuadtree, map::TiledTree>;
TYPED_TEST_SUITE(MapFileRoundTrip, Storages);

TYPED_TEST(MapFileRoundTrip, SaveThenLoadGivesTheSameMap) {
  TempDir dir;
  TypeParam original = make_storage<TypeParam>();
  fill(original, random_cells(11));
  const std::uint64_t stored = save_map(dir / "m.bmap", original);
  EXPECT_EQ(stored, read_map_info(dir / "m.bmap").stored_checksum);
  TypeParam loaded = make_storage<TypeParam>();
  load_map_into(dir / "m.bmap", loaded);
  EXPECT_EQ(map::content_checksum(loaded), map::content_checksum(original));
  EXPECT_TRUE(same_bits(cells_of(loaded), cells_of(original)));
  EXPECT_EQ(loaded.known_cells(), original.known_cells());
  EXPECT_EQ(loaded.known_bounds(), original.known_bounds());
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.bmap"});  // no temporary left behind
}

TYPED_TEST(MapFileRoundTrip, EveryStorageWritesTheSameBytes) {
  // The file depends on the content only: the reference grid's file, byte for byte.
  TempDir dir;
  const auto cells = random_cells(12);
  map::DenseGrid grid = make_storage<map::DenseGrid>();
  fill(grid, cells);
  TypeParam s = make_storage<TypeParam>();
  fill(s, cells);
  save_map(dir / "grid.bmap", grid);
  save_map(dir / "other.bmap", s);
  EXPECT_EQ(read_bytes(dir / "grid.bmap"), read_bytes(dir / "other.bmap"));
}

TYPED_TEST(MapFileRoundTrip, LoadsIntoEveryOtherStorage) {
  TempDir dir;
  TypeParam source = make_storage<TypeParam>();
  fill(source, random_cells(13));
  save_map(dir / "m.bmap", source);
  const std::uint64_t want = map::content_checksum(source);
  auto check = [&](auto target) {
    load_map_into(dir / "m.bmap", target);
    EXPECT_EQ(map::content_checksum(target), want);
    EXPECT_EQ(target.known_bounds(), source.known_bounds());
  };
  check(make_storage<map::DenseGrid>());
  check(make_storage<map::Quadtree>());
  check(make_storage<map::CachedQuadtree>());
  check(make_storage<map::TiledTree>());
}

TYPED_TEST(MapFileRoundTrip, LoadReplacesWhatTheStorageHeld) {
  TempDir dir;
  TypeParam source = make_storage<TypeParam>();
  fill(source, random_cells(14));
  save_map(dir / "m.bmap", source);
  TypeParam target = make_storage<TypeParam>();
  fill(target, random_cells(99));  // overlapping and disjoint cells, other values
  target.update_window({3, 4});
  load_map_into(dir / "m.bmap", target);
  EXPECT_TRUE(same_bits(cells_of(target), cells_of(source)));
}

TYPED_TEST(MapFileRoundTrip, EmptyMap) {
  TempDir dir;
  TypeParam empty = make_storage<TypeParam>();
  save_map(dir / "e.bmap", empty);
  EXPECT_EQ(std::filesystem::file_size(dir / "e.bmap"), 72u);
  TypeParam loaded = make_storage<TypeParam>();
  loaded.set({1, 1}, Cell{1.0f, 1.0f});
  load_map_into(dir / "e.bmap", loaded);
  EXPECT_EQ(loaded.known_cells(), 0u);
  const MapFileInfo info = read_map_info(dir / "e.bmap");
  EXPECT_EQ(info.known_cells, 0u);
  EXPECT_EQ(info.tiles, 0u);
  EXPECT_FALSE(info.bounds.has_value());
  EXPECT_TRUE(info.checksum_ok);
}

TEST(MapFile, QuantisedTiledTreeRoundTripsExactly) {
  // Its values are on the quantisation grid already, so setting them again changes nothing.
  TempDir dir;
  map::TiledTree q(map::MapGeometry(kResolution), {}, map::TiledTreeOptions{.quantised = true});
  fill(q, random_cells(15));
  save_map(dir / "q.bmap", q);
  map::TiledTree back(map::MapGeometry(kResolution), {}, map::TiledTreeOptions{.quantised = true});
  load_map_into(dir / "q.bmap", back);
  EXPECT_EQ(map::content_checksum(back), map::content_checksum(q));
  map::DenseGrid plain = make_storage<map::DenseGrid>();  // and a plain storage holds them as is
  load_map_into(dir / "q.bmap", plain);
  EXPECT_EQ(map::content_checksum(plain), map::content_checksum(q));
}

TEST(MapFile, LoadMapTakesTheFilesResolutionIntoTheStorageAsked) {
  TempDir dir;
  map::TiledTree original(map::MapGeometry(0.2));
  fill(original, random_cells(12));
  save_map(dir / "m.bmap", original);
  for (const map::StorageKind kind : {map::StorageKind::kGrid, map::StorageKind::kTiled}) {
    const map::ElevationMap loaded = load_map(dir / "m.bmap", kind);
    EXPECT_EQ(loaded.kind(), kind);
    EXPECT_EQ(loaded.geometry().resolution(), 0.2);
    EXPECT_EQ(map::content_checksum(loaded), map::content_checksum(original));
  }
  EXPECT_THROW(load_map(dir / "none.bmap", map::StorageKind::kTiled), FormatError);
}

TEST(MapFile, CellsAtTheEndsOfTheIndexRange) {
  TempDir dir;
  constexpr std::int32_t lo = std::numeric_limits<std::int32_t>::min();
  constexpr std::int32_t hi = std::numeric_limits<std::int32_t>::max();
  map::TiledTree t = make_storage<map::TiledTree>();
  t.set({lo, lo}, Cell{1.0f, 0.1f});
  t.set({hi, hi}, Cell{2.0f, 0.2f});
  t.set({lo, hi}, Cell{3.0f, 0.3f});
  t.set({0, -1}, Cell{4.0f, 0.4f});
  save_map(dir / "x.bmap", t);
  map::Quadtree q = make_storage<map::Quadtree>();
  load_map_into(dir / "x.bmap", q);
  EXPECT_TRUE(same_bits(cells_of(q), cells_of(t)));
  const MapFileInfo info = read_map_info(dir / "x.bmap");
  ASSERT_TRUE(info.bounds.has_value());
  EXPECT_EQ(*info.bounds, (CellBox{{lo, lo}, {hi, hi}}));  // max saturates, as known_bounds()
  EXPECT_EQ(info.bounds, t.known_bounds());
  EXPECT_EQ(info.tiles, 4u);
}

// --- the format itself ---------------------------------------------------------------------

TEST(MapFile, WriterProducesTheDocumentedBytes) {
  TempDir dir;
  map::DenseGrid g = make_storage<map::DenseGrid>();
  g.set({1, 2}, Cell{2.0f, 0.125f});
  g.set({-1, -9}, Cell{-2.5f, 0.25f});
  g.set({0, 0}, Cell{1.0f, 0.5f});
  save_map(dir / "m.bmap", g);
  EXPECT_EQ(read_bytes(dir / "m.bmap"), three_cell_file());
}

TEST(MapFile, ReaderLoadsAHandMadeFile) {
  TempDir dir;
  write_bytes(dir / "m.bmap", three_cell_file());
  map::Quadtree q = make_storage<map::Quadtree>();
  load_map_into(dir / "m.bmap", q);
  const std::map<CellIndex, Cell> want = {
      {{-1, -9}, {-2.5f, 0.25f}}, {{0, 0}, {1.0f, 0.5f}}, {{1, 2}, {2.0f, 0.125f}}};
  EXPECT_TRUE(same_bits(cells_of(q), want));
}

TEST(MapFile, InfoDescribesTheFile) {
  TempDir dir;
  map::TiledTree t = make_storage<map::TiledTree>();
  const auto cells = random_cells(16);
  fill(t, cells);
  save_map(dir / "m.bmap", t);
  const MapFileInfo info = read_map_info(dir / "m.bmap");
  EXPECT_EQ(info.path, dir / "m.bmap");
  EXPECT_EQ(info.version, 1u);
  EXPECT_EQ(info.resolution, kResolution);
  EXPECT_EQ(info.known_cells, t.known_cells());
  EXPECT_EQ(info.tiles, t.tile_count());
  EXPECT_EQ(info.bounds, t.known_bounds());
  EXPECT_EQ(info.file_size, std::filesystem::file_size(dir / "m.bmap"));
  EXPECT_EQ(info.file_size, 72 + 16 * info.tiles + 8 * info.known_cells);
  EXPECT_TRUE(info.checksum_ok);
  EXPECT_EQ(info.stored_checksum, info.computed_checksum);

  // A damaged payload is reported, not thrown: the header can still say what the file claims.
  std::string bytes = read_bytes(dir / "m.bmap");
  bytes[200] = static_cast<char>(bytes[200] ^ 0x10);
  write_bytes(dir / "bad.bmap", bytes);
  const MapFileInfo bad = read_map_info(dir / "bad.bmap");
  EXPECT_FALSE(bad.checksum_ok);
  EXPECT_EQ(bad.known_cells, info.known_cells);
  EXPECT_NE(bad.stored_checksum, bad.computed_checksum);
}

// --- rejections ----------------------------------------------------------------------------

TEST(MapFile, RejectsMissingAndEmptyFiles) {
  TempDir dir;
  EXPECT_NE(load_error(dir / "nope.bmap").find("cannot open"), std::string::npos);
  write_bytes(dir / "empty.bmap", "");
  EXPECT_NE(load_error(dir / "empty.bmap").find("truncated"), std::string::npos);
  std::filesystem::create_directory(dir / "d.bmap");
  EXPECT_NE(load_error(dir / "d.bmap").find("not a regular file"), std::string::npos);
  EXPECT_THROW(read_map_info(dir / "nope.bmap"), FormatError);
}

TEST(MapFile, EveryTruncationIsRejectedAndNamesTheFile) {
  TempDir dir;
  const std::string full = three_cell_file();
  for (std::size_t n = 0; n < full.size(); ++n) {
    std::string name = std::to_string(n);
    name += ".bmap";  // appended: GCC 12 warns falsely (-Wrestrict) about "t" + std::string
    const auto p = dir / name;
    write_bytes(p, full.substr(0, n));
    const std::string e = load_error(p);
    ASSERT_NE(e, "") << n << " bytes loaded";
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find("truncated"), std::string::npos) << n << ": " << e;
    EXPECT_THROW(read_map_info(p), FormatError) << n;
  }
}

TEST(MapFile, EverySingleByteCorruptionIsRejected) {
  TempDir dir;
  map::TiledTree t = make_storage<map::TiledTree>();
  fill(t, random_cells(17));
  save_map(dir / "m.bmap", t);
  const std::string good = read_bytes(dir / "m.bmap");
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> bit(0, 7);
  int checksum_messages = 0;
  for (std::size_t at = 0; at < good.size(); at += (at < 96 ? 1 : 37)) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ (1 << bit(rng)));
    write_bytes(dir / "bad.bmap", bad);
    const std::string e = load_error(dir / "bad.bmap");
    ASSERT_NE(e, "") << "flip at byte " << at << " went unnoticed";
    checksum_messages += e.find("checksum mismatch") != std::string::npos;
  }
  EXPECT_GT(checksum_messages, 0);
  // And the storage a failed load was aimed at is untouched.
  map::TiledTree target = make_storage<map::TiledTree>();
  target.set({5, 5}, Cell{1.0f, 2.0f});
  const std::uint64_t before = map::content_checksum(target);
  std::string bad = good;
  bad[good.size() / 2] = static_cast<char>(bad[good.size() / 2] ^ 1);
  write_bytes(dir / "bad.bmap", bad);
  EXPECT_THROW(load_map_into(dir / "bad.bmap", target), FormatError);
  EXPECT_EQ(map::content_checksum(target), before);
}

struct Rejection {
  const char* name;
  std::string bytes;
  const char* message;  // a part of the expected message
};

std::vector<Rejection> rejections() {
  const std::string good = three_cell_file();
  std::vector<Rejection> r;
  auto edit = [&](auto f) {
    std::string s = good;
    f(s);
    return s;
  };
  r.push_back({"wrong magic", edit([](std::string& s) { s[1] = 'b'; }), "wrong magic"});
  r.push_back({"a PNG",
               sealed(edit([](std::string& s) { std::memcpy(s.data(), "\x89PNG\r\n\x1a\n", 8); })),
               "wrong magic"});
  r.push_back({"big-endian marker", sealed(edit([](std::string& s) { set_u32(s, 8, 0x04030201); })),
               "big-endian"});
  r.push_back({"bad marker", sealed(edit([](std::string& s) { set_u32(s, 8, 0x01020305); })),
               "endianness marker"});
  r.push_back({"version 2", sealed(edit([](std::string& s) { set_u32(s, 12, 2); })),
               "unsupported format version 2"});
  r.push_back({"version 0", sealed(edit([](std::string& s) { set_u32(s, 12, 0); })),
               "unsupported format version 0"});
  r.push_back({"NaN resolution", sealed(edit([](std::string& s) {
                 set_u64(s, 16, std::bit_cast<std::uint64_t>(std::nan("")));
               })),
               "invalid resolution"});
  r.push_back(
      {"negative resolution",
       sealed(edit([](std::string& s) { set_u64(s, 16, std::bit_cast<std::uint64_t>(-0.1)); })),
       "invalid resolution"});
  r.push_back(
      {"tile side", sealed(edit([](std::string& s) { set_u32(s, 56, 16); })), "tile side 16"});
  r.push_back({"flags", sealed(edit([](std::string& s) { set_u32(s, 60, 1); })), "flags"});
  // Hostile counts: each would make a naive reader allocate exabytes.
  r.push_back({"huge cell count",
               sealed(edit([](std::string& s) { set_u64(s, 24, std::uint64_t{1} << 61); })),
               "more than"});
  r.push_back({"huge tile count",
               sealed(edit([](std::string& s) { set_u64(s, 32, ~std::uint64_t{0}); })),
               "more than"});
  r.push_back({"more cells than tiles hold",
               sealed(edit([](std::string& s) { set_u64(s, 32, 0); })), "impossible counts"});
  r.push_back(
      {"counts off by one", sealed(edit([](std::string& s) { set_u64(s, 24, 2); })), "too long"});
  r.push_back({"trailing bytes", sealed(good + std::string(8, '\0')), "too long"});
  r.push_back({"checksum", edit([](std::string& s) { s[70] = static_cast<char>(s[70] ^ 4); }),
               "checksum mismatch"});
  r.push_back({"wrong bounds", sealed(edit([](std::string& s) { set_u32(s, 48, 2); })), "bounds"});
  r.push_back({"inverted bounds", sealed(edit([](std::string& s) { set_u32(s, 40, 5); })),
               "invalid bounds"});
  // Tiles that lie, with a valid checksum.
  const std::string head3 = header(kResolution, 3, 2, -1, -9, 1, 2);
  r.push_back({"tiles out of order",
               hand_file(head3, {{0, 0, {{0, {1.0f, 0.5f}}, {10, {2.0f, 0.125f}}}},
                                 {-1, -2, {{63, {-2.5f, 0.25f}}}}}),
               "out of order"});
  r.push_back({"repeated tile",
               hand_file(header(kResolution, 2, 2, 0, 0, 1, 2),
                         {{0, 0, {{0, {1.0f, 0.5f}}}}, {0, 0, {{10, {2.0f, 0.125f}}}}}),
               "repeated"});
  r.push_back({"empty tile",
               hand_file(header(kResolution, 2, 2, 0, 0, 0, 0),
                         {{-1, -1, {}}, {0, 0, {{0, {1.0f, 0.5f}}, {1, {1.0f, 0.5f}}}}}),
               "has no known cell"});
  r.push_back(
      {"tile out of range",
       hand_file(header(kResolution, 1, 1, 0, 0, 0, 0), {{1 << 28, 0, {{0, {1.0f, 0.5f}}}}}),
       "outside the 32-bit cell range"});
  r.push_back({"NaN height",
               hand_file(header(kResolution, 1, 1, 0, 0, 0, 0),
                         {{0, 0, {{0, {std::numeric_limits<float>::quiet_NaN(), 0.5f}}}}}),
               "cell (0, 0) holds height nan"});
  r.push_back({"infinite height",
               hand_file(header(kResolution, 1, 1, 0, 0, 0, 0),
                         {{0, 0, {{0, {std::numeric_limits<float>::infinity(), 0.5f}}}}}),
               "holds height inf"});
  r.push_back({"negative variance",
               hand_file(header(kResolution, 1, 1, 0, 0, 0, 0), {{0, 0, {{0, {1.0f, -0.5f}}}}}),
               "variance -0.5"});
  // A tile mask with more cells than the header says, sizes still consistent: 2 tiles, 3 cells
  // promised, the first tile claims 3 and the second 0 cells of the bytes.
  {
    std::string s = head3;
    put_u32(s, 0);
    put_u32(s, 0);
    put_u64(s, 0b111);
    for (int k = 0; k < 6; ++k) put_f32(s, 0.5f);
    put_u32(s, 0);
    put_u32(s, 1);
    put_u64(s, 0);
    s.append(8, '\0');
    r.push_back({"cells in the wrong tile", sealed(s), "has no known cell"});
  }
  {
    std::string s = header(kResolution, 1, 1, 0, 0, 0, 0);
    put_u32(s, 0);
    put_u32(s, 0);
    put_u64(s, 0b11);  // two cells, but the header's size has room for one
    put_f32(s, 0.5f);
    put_f32(s, 0.5f);
    s.append(8, '\0');
    r.push_back({"mask overruns", sealed(s), "runs past the end"});
  }
  return r;
}

TEST(MapFile, RejectsBrokenAndHostileFilesNamingTheFileAndTheProblem) {
  TempDir dir;
  for (const Rejection& r : rejections()) {
    SCOPED_TRACE(r.name);
    const auto p = dir / "bad.bmap";
    write_bytes(p, r.bytes);
    const std::string e = load_error(p);
    ASSERT_NE(e, "") << "loaded";
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find(r.message), std::string::npos) << e;
  }
}

TEST(MapFile, InfoRejectsWhatTheHeaderGivesAway) {
  TempDir dir;
  for (const Rejection& r : rejections()) {
    const std::string m = r.message;
    // read_map_info reads the header only (and reports the checksum); tile checks are the
    // loader's.
    const bool header_problem = m == "wrong magic" || m == "big-endian" ||
                                m == "endianness marker" || m.starts_with("unsupported") ||
                                m == "invalid resolution" || m == "tile side 16" || m == "flags" ||
                                m == "more than" || m == "impossible counts" || m == "too long" ||
                                m == "invalid bounds";
    if (!header_problem) continue;
    SCOPED_TRACE(r.name);
    write_bytes(dir / "bad.bmap", r.bytes);
    try {
      read_map_info(dir / "bad.bmap");
      ADD_FAILURE() << "accepted";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(r.message), std::string::npos) << e.what();
    }
  }
}

TEST(MapFile, ResolutionMustMatchTheStorage) {
  TempDir dir;
  map::DenseGrid g(map::MapGeometry(0.05));
  g.set({1, 1}, Cell{1.0f, 0.1f});
  save_map(dir / "m.bmap", g);
  map::TiledTree t = make_storage<map::TiledTree>();  // 0.075 m
  t.set({2, 2}, Cell{2.0f, 0.2f});
  const std::uint64_t before = map::content_checksum(t);
  try {
    load_map_into(dir / "m.bmap", t);
    ADD_FAILURE() << "loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution 0.05"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find((dir / "m.bmap").string()), std::string::npos);
  }
  EXPECT_EQ(map::content_checksum(t), before);
}

// --- atomicity -----------------------------------------------------------------------------

// Lowers the process's file-size limit for its lifetime, so that writes past it fail with EFBIG
// the way a full disk fails them (SIGXFSZ ignored, as a daemon would).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim = old_;
    lim.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &lim);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(MapFile, AFailedWriteLeavesTheOldFileIntact) {
  TempDir dir;
  const auto p = dir / "m.bmap";
  map::TiledTree small = make_storage<map::TiledTree>();
  small.set({0, 0}, Cell{1.0f, 0.5f});
  save_map(p, small);
  const std::string old_bytes = read_bytes(p);

  map::TiledTree big = make_storage<map::TiledTree>();
  fill(big, random_cells(18));
  {
    const FileSizeLimit limit(4096);  // the big map's file is larger
    EXPECT_THROW(save_map(p, big), std::runtime_error);
  }
  EXPECT_EQ(read_bytes(p), old_bytes);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.bmap"});  // temporary removed
  map::DenseGrid g = make_storage<map::DenseGrid>();
  load_map_into(p, g);
  EXPECT_EQ(map::content_checksum(g), map::content_checksum(small));

  // A cell a file may not hold is refused before anything is written.
  big.set({3, 3}, Cell{std::numeric_limits<float>::quiet_NaN(), 0.1f});
  try {
    save_map(p, big);
    ADD_FAILURE() << "saved a NaN";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cell (3, 3)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_bytes(p), old_bytes);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"m.bmap"});

  // And a successful save replaces it.
  big.set({3, 3}, Cell{0.0f, 0.1f});
  save_map(p, big);
  map::Quadtree q = make_storage<map::Quadtree>();
  load_map_into(p, q);
  EXPECT_EQ(map::content_checksum(q), map::content_checksum(big));
}

}  // namespace
}  // namespace burrow::io
