#include "burrow/ros/offline_map.h"

#include "burrow/explore/explorer.h"
#include "burrow/explore/replay.h"
#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"

namespace burrow::ros {

OfflineMapResult build_offline_map(const NodeParams& params, sensor::CloudSource& source,
                                   const std::filesystem::path& map_file) {
  validate(params);
  explore::Explorer ex(explorer_config(params), storage_kind(params));
  const explore::ReplayStats stats = explore::replay(ex, source);
  if (!map_file.empty()) io::save_map(map_file, ex.map());
  return OfflineMapResult{stats.clouds, stats.points, ex.map().known_cells(),
                          map::content_checksum(ex.map())};
}

}  // namespace burrow::ros
