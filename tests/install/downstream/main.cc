// Fuses two measurements into a TiledTree, saves and re-reads the map, parses a cloud: the
// installed headers, libraries and their dependencies all work from outside the source tree.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "burrow/io/map_file.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/recording/cloud_files.h"

// The installed headers are reached through the burrow/ prefix only: a user's own "map/cell.h"
// can never be taken for burrow's, nor burrow's for the user's.
#if __has_include("map/cell.h") || __has_include("io/map_file.h")
#error "burrow's headers are on the include path without their burrow/ prefix"
#endif

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  burrow::map::TiledTree tree;
  // Equal variances: the fused height is the mean, the variance halves (equations (1)-(2)).
  tree.fuse({3, -4}, {1.0f, 0.04f});
  tree.fuse({3, -4}, {2.0f, 0.04f});
  const std::filesystem::path file = argv[1];
  burrow::io::save_map(file, tree);
  const burrow::io::MapFileInfo info = burrow::io::read_map_info(file);
  burrow::map::TiledTree loaded;
  burrow::io::load_map_into(file, loaded);
  const auto cell = loaded.find({3, -4});
  const std::string xyz = "1 2 3\n";
  const auto cloud = burrow::recording::parse_xyz(
      {reinterpret_cast<const std::uint8_t*>(xyz.data()), xyz.size()}, "inline");
  std::printf("known %llu checksum_ok %d height %.3f variance %.3f points %zu\n",
              static_cast<unsigned long long>(info.known_cells), info.checksum_ok ? 1 : 0,
              cell ? static_cast<double>(cell->height) : -1.0,
              cell ? static_cast<double>(cell->variance) : -1.0, cloud.size());
  return 0;
}
