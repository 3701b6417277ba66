#pragma once

// The node's saved state, for ~save_map, the autosave and the shutdown save, and what ~resume
// loads back. A save is a pair of files:
//   <path>             the map (io::save_map's .burrow format, written atomically);
//   <path>.state.json  what that map is (the file's own XXH3 checksum, its known cells and
//                      content checksum), the parameters it was made with, and in exploration
//                      mode the explorer's memory (frontiers, route graph, given-up spots).
// Each save first moves the pair it replaces to <path>.previous and <path>.previous.state.json,
// and only when that pair checks out: a damaged save never displaces a good one. A crash at any
// moment of a save leaves at least one pair that checks out (the state names its map by
// checksum, so a map and a state from different steps of the rotation still pair up; see
// NodeSave tests). Plain C++20, no ROS header: the node's ROS side calls it through
// MappingBackend.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "burrow/explore/exploration_core.h"
#include "burrow/ros/node_params.h"

namespace burrow::ros {

inline constexpr int kNodeStateVersion = 1;

struct SaveFiles {
  std::filesystem::path map;
  std::filesystem::path state;
};
/// 'path', for messages (built by appends: GCC 12 warns, -Wrestrict, a false positive, on
/// "'" + path.string() + "'").
std::string quoted_path(const std::filesystem::path& p);

/// {path, path.state.json}
SaveFiles current_save(const std::filesystem::path& path);
/// {path.previous, path.previous.state.json}
SaveFiles previous_save(const std::filesystem::path& path);

/// What a state file says about its map, and the rest of it.
struct SavedState {
  std::uint64_t map_file_checksum = 0;  ///< io::MapFileInfo::stored_checksum of the map file
  std::uint64_t known_cells = 0;
  std::uint64_t content_checksum = 0;  ///< map::content_checksum
  NodeParams params;                   ///< the mapping parameters it was saved with (see below)
  /// Clouds integrated into the map, over every run that continued it, and the stamp of the
  /// last one (nothing before the first).
  std::int64_t clouds = 0;
  std::optional<double> last_cloud_stamp_s;
  std::optional<explore::ExplorerMemory> explorer;
};

/// The state file's JSON: version, the map's identity, the clouds in it, the parameters that decide
/// what a resumed map and memory mean (mode, resolution, storage, robot, gmax, robot_radius,
/// window, local_only, strategy, fusion_conflict_sigmas) and the explorer's memory when there is
/// one.
nlohmann::json node_state_json(const SavedState& state);
/// Throws std::invalid_argument naming the field for anything missing or of the wrong type.
SavedState node_state_from_json(const nlohmann::json& j);

/// A pair of files that checks out: the state parses, the map file's header, size and checksum
/// are sound, and the state names that map (file checksum and known cells).
struct CheckedSave {
  SaveFiles files;
  SavedState state;
};
/// The pair `files` if it checks out, else what is wrong with it (naming the file) in `problem`.
std::optional<CheckedSave> check_save(const SaveFiles& files, std::string* problem = nullptr);

/// The newest save to resume from at `path`: the current pair, else a map and a state of the two
/// pairs that belong together (a save stopped half way), else the previous pair. Nothing when no
/// file of either pair exists. Throws std::runtime_error listing what is wrong with each pair
/// when files exist but none checks out (they are left as they are).
std::optional<CheckedSave> find_save(const std::filesystem::path& path);

/// Before a new save to `path`: the pair there becomes the previous one when it checks out, or
/// when `known_good` (the caller wrote or resumed from it in this process and nothing else
/// writes there). A pair that does not check out is left to be overwritten, and the previous
/// pair stays.
void rotate_save(const std::filesystem::path& path, bool known_good);

/// Refuses (std::invalid_argument naming the parameter and both values) to resume an explorer
/// memory saved with other exploration parameters (robot, gmax, robot_radius, window,
/// local_only, strategy, resolution): the memory's route graph and spots mean something only
/// for the configuration that made them. A map alone resumes under any of them but the
/// resolution.
void check_resumable(const SavedState& saved, const NodeParams& now);

}  // namespace burrow::ros
