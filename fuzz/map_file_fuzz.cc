// Fuzz target: the saved-map reader (io::read_map_info, io::load_map_into).
//
// The input is a map file WITHOUT its trailing checksum: the target appends the XXH3-64 of the
// input, so mutations get past the checksum and reach the header, tile and value validation
// (with a random checksum almost every input would stop there). The raw input is read too,
// which exercises the checksum-mismatch path. A file the reader accepts must load into a
// storage with exactly the known-cell count its header claims.

#include <cstdlib>

#include "burrow/io/map_file.h"
#include "burrow/map/tiled_tree.h"
#include "fuzz_input.h"

namespace {

void read_one(const std::filesystem::path& path) {
  using namespace burrow;
  try {
    const io::MapFileInfo info = io::read_map_info(path);
    map::TiledTree tree{map::MapGeometry(info.resolution)};
    io::load_map_into(path, tree);
    if (tree.known_cells() != info.known_cells) std::abort();
  } catch (const io::FormatError&) {
    // Rejected with a message: the expected outcome for a broken file.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  burrow::fuzz::read_with_checksum_and_raw("map_file", data, size, read_one);
  return 0;
}
