// Fuzz target: the 3D map file reader (io::load_map3d).
//
// The input is a 3D map file WITHOUT its trailing checksum: the target appends the XXH3-64 of the
// input, so mutations get past the checksum and reach the header, brick and value validation.
// The raw input is read too, which exercises the checksum-mismatch path. A file the reader
// accepts must hold a map that saves back to a file loading to the same map.

#include <cstdlib>

#include "burrow/io/map3d_file.h"
#include "burrow/map3d/checksum.h"
#include "fuzz_input.h"

namespace {

void read_one(const std::filesystem::path& path) {
  using namespace burrow;
  try {
    const map3d::TiledOccupancyMap map = io::load_map3d(path);
    const std::filesystem::path again = path.string() + ".again";
    io::save_map3d(map, again);
    const map3d::TiledOccupancyMap back = io::load_map3d(again);
    std::filesystem::remove(again);
    if (back.known_voxels() != map.known_voxels() ||
        map3d::content_checksum(back) != map3d::content_checksum(map)) {
      std::abort();
    }
  } catch (const io::FormatError&) {
    // Rejected with a message: the expected outcome for a broken file.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  burrow::fuzz::read_with_checksum_and_raw("map3d_file", data, size, read_one);
  return 0;
}
