#pragma once

// A saved map file (.burrow) loaded for the `info` and `export` commands: into a TiledTree, the
// sparse storage, so that a kilometre-long tunnel map costs what its known cells cost.

#include <filesystem>
#include <string>

#include "burrow/io/map_file.h"
#include "burrow/map/tiled_tree.h"
#include "commands.h"

namespace burrow::cli {

struct SavedMap {
  io::MapFileInfo info;
  map::TiledTree tree;
};

// Throws UserError naming the file for a missing, damaged or unsupported file.
inline SavedMap load_saved_map(const std::string& path) {
  if (!std::filesystem::exists(path)) throw UserError("no such file: " + path);
  try {
    SavedMap m{io::read_map_info(path), map::TiledTree{}};
    m.tree = map::TiledTree(map::MapGeometry(m.info.resolution));
    io::load_map_into(path, m.tree);
    return m;
  } catch (const io::FormatError& e) {
    throw UserError(e.what());
  }
}

}  // namespace burrow::cli
