#include "burrow/offline/offline_map.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/mapping/elevation_mapper.h"
#include "burrow/report/outputs.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"

namespace burrow::offline {
namespace {

// The frames of a recording held in memory.
class FrameList final : public sensor::CloudSource {
 public:
  explicit FrameList(std::vector<sensor::StampedCloud> frames) : frames_(std::move(frames)) {}
  bool next(sensor::StampedCloud& out) override {
    if (next_ == frames_.size()) return false;
    out = frames_[next_++];
    return true;
  }
  std::string describe() const override { return "frames in memory"; }

 private:
  std::vector<sensor::StampedCloud> frames_;
  std::size_t next_ = 0;
};

// A camera 0.25 m above a floor with a 6 cm step at x = 2 m, moving 0.3 m along x per frame.
std::vector<sensor::StampedCloud> walk_over_a_step(int frames) {
  std::vector<sensor::StampedCloud> out;
  for (int f = 0; f < frames; ++f) {
    sensor::StampedCloud c;
    c.stamp_s = 0.2 * f;
    const double x0 = 0.3 * f;
    c.sensor_pose = sensor::Pose::Identity();
    c.sensor_pose.translation() << x0, 0.0, 0.25;
    for (double dx = 0.4; dx < 3.0; dx += 0.02) {
      for (double y = -1.0; y <= 1.0; y += 0.02) {
        const double z = (x0 + dx > 2.0) ? 0.06 : 0.0;
        c.points.points.emplace_back(static_cast<float>(dx), static_cast<float>(y),
                                     static_cast<float>(z - 0.25));
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("burrow_offline_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

// build_map maps with robot::explorer_config of its robot: the same clouds through an
// ElevationMapper with robot::mapper_config give the same map, cell for cell.
TEST(OfflineMap, MapsAsTheMapperWithTheRobotsConfiguration) {
  MapConfig config;
  config.robot = "hexapod";
  config.options.resolution = 0.05;
  const auto dir = fresh_dir("mapper");
  FrameList source(walk_over_a_step(8));
  const nlohmann::json rep = build_map(source, config, dir);

  robot::ExplorerOptions options;
  options.resolution = 0.05;
  mapping::ElevationMapper mapper(robot::mapper_config(robot::hexapod_profile(), options));
  for (const sensor::StampedCloud& c : walk_over_a_step(8)) {
    mapper.integrate(c.points, c.sensor_pose,
                     map::Point2{c.sensor_pose.translation().x(), c.sensor_pose.translation().y()},
                     c.stamp_s);
  }
  ASSERT_GT(mapper.map().known_cells(), 1000u);
  const std::uint64_t expected =
      mapper.map().visit([](const auto& s) { return map::content_checksum(s); });
  EXPECT_EQ(rep["map"]["checksum"], report::hex64(expected));
  EXPECT_EQ(rep["map"]["known_cells"], mapper.map().known_cells());
  EXPECT_EQ(rep["clouds_read"], 8);
  EXPECT_EQ(rep["robot"], "hexapod");
  for (const char* file : {"map.burrow", "map.npy", "map_variance.npy", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
  }
  std::filesystem::remove_all(dir);
}

TEST(OfflineMap, OptionsOutOfRangeAreErrorsBeforeAnyOutput) {
  const auto dir = fresh_dir("bad");
  for (const double resolution : {0.0, -0.05}) {
    MapConfig config;
    config.options.resolution = resolution;
    FrameList source(walk_over_a_step(1));
    EXPECT_THROW(build_map(source, config, dir), std::invalid_argument) << resolution;
  }
  MapConfig config;
  config.options.window_half_extent_m = 0.0;
  FrameList source(walk_over_a_step(1));
  EXPECT_THROW(build_map(source, config, dir), std::invalid_argument);
  config = MapConfig{};
  config.robot = "tracked";
  EXPECT_THROW(build_map(source, config, dir), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "map.burrow"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace burrow::offline
