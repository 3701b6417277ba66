// The node's saves (ros/node_save.h) through the mapping backend, as the node uses them: a save
// loads back bit for bit, with the explorer's memory in exploration mode; each save keeps the
// one before as the previous pair; a damaged save is refused with a message naming the file,
// falls back to the previous pair, and never displaces it; a save stopped half way through its
// rotation still resumes; parameters that do not fit the save are refused.
#include "burrow/ros/node_save.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "burrow/io/map_file.h"
#include "burrow/ros/mapping_backend.h"
#include "floor_cloud.h"
#include "temp_dir.h"

namespace burrow::ros {
namespace {

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

nlohmann::json state_of(const std::filesystem::path& map_path) {
  std::ifstream in(current_save(map_path).state);
  return nlohmann::json::parse(in);
}

NodeParams params_at(const std::filesystem::path& path, const std::string& mode = "mapping") {
  NodeParams p;
  p.mode = mode;
  p.save_path = path.string();
  return p;
}

// A backend that saved two maps to `path`: one cloud, then two.
std::unique_ptr<MappingBackend> saved_twice(const std::filesystem::path& path) {
  auto backend = make_mapping_backend(params_at(path));
  backend->integrate(floor_cloud(0.0, 0.0));
  backend->save(path.string());
  backend->integrate(floor_cloud(2.0, 1.0));
  backend->save(path.string());
  return backend;
}

TEST(NodeSave, ASaveResumesBitForBit) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = make_mapping_backend(params_at(path));
  for (int k = 0; k < 5; ++k) backend->integrate(floor_cloud(0.5 * k, 0.1 * k));
  const std::size_t known = backend->known_cells();
  ASSERT_GT(known, 500u);
  const std::string said = backend->save(path.string());
  EXPECT_NE(said.find(std::to_string(known) + " known cells"), std::string::npos) << said;

  NodeParams resume = params_at(path);
  resume.resume = true;
  resume.storage = "quadtree";  // a map resumes into any storage
  std::string report;
  auto again = make_mapping_backend(resume, &report);
  EXPECT_EQ(again->known_cells(), known);
  EXPECT_NE(report.find("resumed " + std::to_string(known) + " known cells"), std::string::npos)
      << report;
  // Saved again, the same map gives the same bytes (the format does not depend on the storage).
  const auto path2 = dir.path() / "again.burrow";
  again->save(path2.string());
  EXPECT_EQ(bytes_of(path), bytes_of(path2));
  // Mapping goes on into the resumed map.
  again->integrate(floor_cloud(5.0, 1.0));
  EXPECT_GT(again->known_cells(), known);
}

TEST(NodeSave, ExplorationResumesTheExplorersMemory) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = make_mapping_backend(params_at(path, "exploration"));
  for (int k = 0; k < 4; ++k) {
    backend->integrate(floor_cloud(0.5 * k, 0.5 * k));
    backend->decide(PlanarPose{0.5 * k, 0.0, 0.0}, 0.5 * k);
  }
  backend->save(path.string());
  const nlohmann::json saved = state_of(path);
  ASSERT_FALSE(saved.at("explorer").is_null());
  EXPECT_GT(saved.at("explorer").at("decisions").get<int>(), 0);

  NodeParams resume = params_at(path, "exploration");
  resume.resume = true;
  std::string report;
  auto again = make_mapping_backend(resume, &report);
  EXPECT_NE(report.find("with the explorer's memory"), std::string::npos) << report;
  const auto path2 = dir.path() / "again.burrow";
  again->save(path2.string());
  EXPECT_EQ(state_of(path2).at("explorer"), saved.at("explorer"));

  // In mapping mode the map resumes without the memory.
  NodeParams mapping = params_at(path);
  mapping.resume = true;
  auto map_only = make_mapping_backend(mapping, &report);
  EXPECT_EQ(report.find("memory"), std::string::npos) << report;
  EXPECT_EQ(map_only->known_cells(), again->known_cells());
}

TEST(NodeSave, EachSaveKeepsTheOneBeforeAsPrevious) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = make_mapping_backend(params_at(path));
  backend->integrate(floor_cloud(0.0, 0.0));
  backend->save(path.string());
  const std::string first = bytes_of(path);
  const std::size_t first_known = backend->known_cells();
  backend->integrate(floor_cloud(2.0, 1.0));
  backend->save(path.string());
  EXPECT_EQ(bytes_of(previous_save(path).map), first);
  const auto prev = check_save(previous_save(path));
  ASSERT_TRUE(prev.has_value());
  EXPECT_EQ(prev->state.known_cells, first_known);
  const auto cur = check_save(current_save(path));
  ASSERT_TRUE(cur.has_value());
  EXPECT_EQ(cur->state.known_cells, backend->known_cells());
}

TEST(NodeSave, ADamagedSaveIsRefusedFallsBackAndNeverDisplacesTheGoodOne) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = make_mapping_backend(params_at(path));
  backend->integrate(floor_cloud(0.0, 0.0));
  backend->save(path.string());
  const std::size_t good_known = backend->known_cells();
  backend->integrate(floor_cloud(2.0, 1.0));
  backend->save(path.string());
  const std::string good_previous = bytes_of(previous_save(path).map);

  // A bit flipped in the current map: its checksum no longer matches.
  std::string damaged = bytes_of(path);
  damaged[100] = static_cast<char>(damaged[100] ^ 0x10);
  write_bytes(path, damaged);
  std::string problem;
  EXPECT_FALSE(check_save(current_save(path), &problem));
  EXPECT_NE(problem.find(path.string()), std::string::npos) << problem;
  EXPECT_NE(problem.find("damaged"), std::string::npos) << problem;

  NodeParams resume = params_at(path);
  resume.resume = true;
  std::string report;
  auto resumed = make_mapping_backend(resume, &report);
  EXPECT_EQ(resumed->known_cells(), good_known);
  EXPECT_NE(report.find(previous_save(path).map.string()), std::string::npos) << report;
  // The next save overwrites the damaged pair, not the good previous one.
  resumed->integrate(floor_cloud(4.0, 2.0));
  resumed->save(path.string());
  EXPECT_EQ(bytes_of(previous_save(path).map), good_previous);
  EXPECT_TRUE(check_save(current_save(path)).has_value());
}

TEST(NodeSave, NoGoodSaveRefusesToStartAndTouchesNothing) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = saved_twice(path);
  // The current map truncated, the previous state cut short.
  const std::string map_bytes = bytes_of(path);
  write_bytes(path, map_bytes.substr(0, map_bytes.size() / 2));
  const std::string state_bytes = bytes_of(previous_save(path).state);
  write_bytes(previous_save(path).state, state_bytes.substr(0, state_bytes.size() / 2));
  const std::string before[] = {bytes_of(path), bytes_of(current_save(path).state),
                                bytes_of(previous_save(path).map),
                                bytes_of(previous_save(path).state)};
  NodeParams resume = params_at(path);
  resume.resume = true;
  try {
    make_mapping_backend(resume);
    FAIL() << "a resume with no good save started";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(previous_save(path).state.string()), std::string::npos) << what;
  }
  const std::string after[] = {bytes_of(path), bytes_of(current_save(path).state),
                               bytes_of(previous_save(path).map),
                               bytes_of(previous_save(path).state)};
  for (int k = 0; k < 4; ++k) EXPECT_EQ(before[k], after[k]) << k;
}

TEST(NodeSave, ASaveStoppedInItsRotationStillResumes) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = saved_twice(path);
  const std::size_t newest = backend->known_cells();
  // The next save moved the map to the previous path, and stopped: the newest map is at
  // .previous, its state still at the current path.
  std::filesystem::rename(path, previous_save(path).map);
  const auto found = find_save(path);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->files.map, previous_save(path).map);
  EXPECT_EQ(found->files.state, current_save(path).state);
  EXPECT_EQ(found->state.known_cells, newest);
}

TEST(NodeSave, NothingSavedStartsANewMap) {
  TempDir dir;
  NodeParams resume = params_at(dir.path() / "map.burrow");
  resume.resume = true;
  std::string report = "x";
  auto backend = make_mapping_backend(resume, &report);
  EXPECT_EQ(report, "");
  EXPECT_EQ(backend->known_cells(), 0u);
}

TEST(NodeSave, ParametersThatDoNotFitTheSaveAreRefused) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = make_mapping_backend(params_at(path, "exploration"));
  backend->integrate(floor_cloud(0.0, 0.0));
  backend->decide(PlanarPose{0.0, 0.0, 0.0}, 0.0);
  backend->save(path.string());
  const auto refused = [&](NodeParams p, const std::string& name) {
    p.resume = true;
    try {
      make_mapping_backend(p);
      ADD_FAILURE() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("~" + name), std::string::npos) << e.what();
    }
  };
  NodeParams p = params_at(path, "exploration");
  p.robot = "hexapod";
  refused(p, "robot");
  p = params_at(path, "exploration");
  p.strategy = "nearest";  // saved with the default, tour
  refused(p, "strategy");
  p = params_at(path, "mapping");
  p.resolution = 0.1;
  refused(p, "resolution");
  // The map alone (mapping mode) resumes with another robot.
  p = params_at(path, "mapping");
  p.robot = "hexapod";
  p.resume = true;
  EXPECT_EQ(make_mapping_backend(p)->known_cells(), backend->known_cells());
}

TEST(NodeSave, AStateFileThatIsNotOneIsNamed) {
  TempDir dir;
  const auto path = dir.path() / "map.burrow";
  auto backend = make_mapping_backend(params_at(path));
  backend->integrate(floor_cloud(0.0, 0.0));
  backend->save(path.string());
  nlohmann::json j = state_of(path);
  j["version"] = 99;
  write_bytes(current_save(path).state, j.dump());
  std::string problem;
  EXPECT_FALSE(check_save(current_save(path), &problem));
  EXPECT_NE(problem.find("version 99"), std::string::npos) << problem;
  // Another map's state: the pair does not belong together.
  auto other = make_mapping_backend(params_at(dir.path() / "other.burrow"));
  other->integrate(floor_cloud(3.0, 0.0));
  other->save((dir.path() / "other.burrow").string());
  std::filesystem::copy_file(current_save(dir.path() / "other.burrow").state,
                             current_save(path).state,
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_FALSE(check_save(current_save(path), &problem));
  EXPECT_NE(problem.find("describes another map"), std::string::npos) << problem;
}

}  // namespace
}  // namespace burrow::ros
