// Maps a folder of recorded clouds and saves the map: burrow's mapping as a library, without
// the CLI. Usage: map_clouds CLOUDS_DIR POSES_FILE OUT.burrow (poses file: docs/file-formats.md).
#include <cstdio>
#include <exception>

#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/mapping/elevation_mapper.h"
#include "burrow/recording/file_sources.h"

int main(int argc, char** argv) try {
  if (argc != 4) {
    std::fprintf(stderr, "usage: map_clouds CLOUDS_DIR POSES_FILE OUT.burrow\n");
    return 2;
  }
  burrow::recording::CloudFolderSource source(argv[1], argv[2]);
  burrow::ElevationMapper mapper;  // TiledTree, 7.5 cm cells, the library's defaults
  burrow::sensor::StampedCloud frame;
  while (source.next(frame)) {
    const auto check = mapper.integrate(frame.points, frame.sensor_pose, {}, frame.stamp_s);
    if (!check.accepted()) std::fprintf(stderr, "skipped a cloud: %s\n", check.reason.c_str());
  }
  burrow::io::save_map(argv[3], mapper.map());
  std::printf("%zu known cells, checksum %016llx\n", mapper.map().known_cells(),
              static_cast<unsigned long long>(burrow::map::content_checksum(mapper.map())));
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "map_clouds: %s\n", e.what());
  return 1;
}
