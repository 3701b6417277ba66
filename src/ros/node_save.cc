#include "burrow/ros/node_save.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "burrow/io/map_file.h"
#include "burrow/report/explorer_memory_json.h"
#include "burrow/report/outputs.h"

namespace burrow::ros {
namespace {

std::filesystem::path with_suffix(const std::filesystem::path& p, const std::string& suffix) {
  return std::filesystem::path(p.string() + suffix);
}

std::uint64_t parse_hex64(const nlohmann::json& j, const char* name) {
  const std::optional<std::uint64_t> v = report::parse_hex64(j.at(name).get<std::string>());
  if (!v) throw std::invalid_argument(std::string(name) + ": not hex");
  return *v;
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::optional<double> optional_from(const nlohmann::json& j, const char* name) {
  const nlohmann::json& v = j.at(name);
  if (v.is_null()) return std::nullopt;
  return v.get<double>();
}

bool file_exists(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::exists(p, ec);
}

void rename_or_throw(const std::filesystem::path& from, const std::filesystem::path& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    throw std::runtime_error("cannot move " + quoted_path(from) + " to " + quoted_path(to) + ": " +
                             std::strerror(errno));
  }
}

std::string describe_optional(const std::optional<double>& v) {
  if (!v) return "default";
  std::ostringstream s;
  s << *v;
  return s.str();
}

}  // namespace

std::string quoted_path(const std::filesystem::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

SaveFiles current_save(const std::filesystem::path& path) {
  return {path, with_suffix(path, ".state.json")};
}

SaveFiles previous_save(const std::filesystem::path& path) {
  const std::filesystem::path p = with_suffix(path, ".previous");
  return {p, with_suffix(p, ".state.json")};
}

nlohmann::json node_state_json(const SavedState& s) {
  const NodeParams& p = s.params;
  nlohmann::json j = {
      {"version", kNodeStateVersion},
      {"map",
       {{"file_checksum", report::hex64(s.map_file_checksum)},
        {"known_cells", s.known_cells},
        {"checksum", report::hex64(s.content_checksum)}}},
      {"clouds", {{"integrated", s.clouds}, {"last_stamp_s", optional_json(s.last_cloud_stamp_s)}}},
      {"params",
       {{"mode", p.mode},
        {"resolution", p.resolution},
        {"storage", p.storage},
        {"robot", p.robot},
        {"gmax", optional_json(p.gmax)},
        {"robot_radius", optional_json(p.robot_radius)},
        {"window", optional_json(p.window)},
        {"local_only", p.local_only},
        {"strategy", p.strategy},
        {"fusion_conflict_sigmas", p.fusion_conflict_sigmas}}},
      {"explorer", nullptr}};
  if (s.explorer) j["explorer"] = report::explorer_memory_to_json(*s.explorer);
  return j;
}

SavedState node_state_from_json(const nlohmann::json& j) {
  SavedState s;
  try {
    const int version = j.at("version").get<int>();
    if (version != kNodeStateVersion) {
      throw std::invalid_argument("version " + std::to_string(version) + ", this build reads " +
                                  std::to_string(kNodeStateVersion));
    }
    const nlohmann::json& m = j.at("map");
    s.map_file_checksum = parse_hex64(m, "file_checksum");
    s.known_cells = m.at("known_cells").get<std::uint64_t>();
    s.content_checksum = parse_hex64(m, "checksum");
    const nlohmann::json& clouds = j.at("clouds");
    s.clouds = clouds.at("integrated").get<std::int64_t>();
    if (s.clouds < 0) throw std::invalid_argument("clouds.integrated < 0");
    s.last_cloud_stamp_s = optional_from(clouds, "last_stamp_s");
    const nlohmann::json& p = j.at("params");
    s.params.mode = p.at("mode").get<std::string>();
    s.params.resolution = p.at("resolution").get<double>();
    s.params.storage = p.at("storage").get<std::string>();
    s.params.robot = p.at("robot").get<std::string>();
    s.params.gmax = optional_from(p, "gmax");
    s.params.robot_radius = optional_from(p, "robot_radius");
    s.params.window = optional_from(p, "window");
    s.params.local_only = p.at("local_only").get<bool>();
    s.params.strategy = p.at("strategy").get<std::string>();
    s.params.fusion_conflict_sigmas = p.at("fusion_conflict_sigmas").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("state file: ") + e.what());
  } catch (const std::logic_error& e) {  // the checksums and the version above
    throw std::invalid_argument(std::string("state file: ") + e.what());
  }
  const nlohmann::json& e = j.at("explorer");
  if (!e.is_null()) s.explorer = report::explorer_memory_from_json(e);
  return s;
}

std::optional<CheckedSave> check_save(const SaveFiles& files, std::string* problem) {
  const auto fail = [&](const std::string& what) -> std::optional<CheckedSave> {
    if (problem) *problem = what;
    return std::nullopt;
  };
  if (!file_exists(files.map)) return fail(quoted_path(files.map) + " does not exist");
  if (!file_exists(files.state)) return fail(quoted_path(files.state) + " does not exist");
  SavedState state;
  try {
    std::ifstream in(files.state);
    state = node_state_from_json(nlohmann::json::parse(in));
  } catch (const std::exception& e) {
    return fail(quoted_path(files.state) + ": " + e.what());
  }
  io::MapFileInfo info;
  try {
    info = io::read_map_info(files.map);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  if (!info.checksum_ok) {
    return fail(quoted_path(files.map) + " is damaged: its checksum is " +
                report::hex64(info.computed_checksum) + ", it says " +
                report::hex64(info.stored_checksum));
  }
  if (info.stored_checksum != state.map_file_checksum || info.known_cells != state.known_cells) {
    return fail(quoted_path(files.state) + " describes another map than " + quoted_path(files.map) +
                " (map file checksum " + report::hex64(state.map_file_checksum) + ", the file's " +
                report::hex64(info.stored_checksum) + ")");
  }
  return CheckedSave{files, std::move(state)};
}

std::optional<CheckedSave> find_save(const std::filesystem::path& path) {
  const SaveFiles cur = current_save(path);
  const SaveFiles prev = previous_save(path);
  if (!file_exists(cur.map) && !file_exists(cur.state) && !file_exists(prev.map) &&
      !file_exists(prev.state)) {
    return std::nullopt;
  }
  // Newest first: a rotation moves the map before its state, so a save stopped there has the
  // newest map at the previous path and its state still at the current one.
  const SaveFiles order[] = {cur, {prev.map, cur.state}, {cur.map, prev.state}, prev};
  std::string problems;
  for (const SaveFiles& f : order) {
    std::string problem;
    if (auto good = check_save(f, &problem)) return good;
    if (problems.find(problem) == std::string::npos) problems += "\n  " + problem;
  }
  throw std::runtime_error("no save at " + quoted_path(path) + " checks out:" + problems);
}

void rotate_save(const std::filesystem::path& path, bool known_good) {
  const SaveFiles cur = current_save(path);
  if (!file_exists(cur.map) || !file_exists(cur.state)) return;
  if (!known_good && !check_save(cur)) return;
  const SaveFiles prev = previous_save(path);
  rename_or_throw(cur.map, prev.map);
  rename_or_throw(cur.state, prev.state);
}

void check_resumable(const SavedState& saved, const NodeParams& now) {
  const NodeParams& was = saved.params;
  const auto refuse = [](const std::string& name, const std::string& a, const std::string& b) {
    throw std::invalid_argument("parameter ~" + name + ": the save was made with " + a +
                                ", the node runs with " + b +
                                " (resume with the same value, or start a new map)");
  };
  if (was.resolution != now.resolution) {
    refuse("resolution", std::to_string(was.resolution), std::to_string(now.resolution));
  }
  if (!saved.explorer || now.mode != "exploration") return;
  if (was.robot != now.robot) refuse("robot", was.robot, now.robot);
  if (was.strategy != now.strategy) refuse("strategy", was.strategy, now.strategy);
  if (was.local_only != now.local_only) {
    refuse("local_only", was.local_only ? "true" : "false", now.local_only ? "true" : "false");
  }
  if (was.gmax != now.gmax)
    refuse("gmax", describe_optional(was.gmax), describe_optional(now.gmax));
  if (was.robot_radius != now.robot_radius) {
    refuse("robot_radius", describe_optional(was.robot_radius),
           describe_optional(now.robot_radius));
  }
  if (was.window != now.window) {
    refuse("window", describe_optional(was.window), describe_optional(now.window));
  }
}

}  // namespace burrow::ros
