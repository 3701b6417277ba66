// Writes the fuzzers' seed corpora: small valid files of every format, made by burrow's own
// writers, so the fuzzers start from inputs that reach deep into each parser.
//   fuzz_seeds DIR     writes DIR/<target>/<name> (the committed copies are in fuzz/corpus/)

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "burrow/io/map3d_file.h"
#include "burrow/io/map_file.h"
#include "burrow/io/npy.h"
#include "burrow/io/png_image.h"
#include "burrow/map/tiled_tree.h"

#ifdef BURROW_BAG_SEEDS
#include <cmath>
#include <limits>

#include "burrow/ros/bridge/bag_recorder.h"
#endif

namespace {

namespace fs = std::filesystem;
using namespace burrow;

std::vector<char> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& p, const std::vector<char>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// The map file fuzzers append the checksum themselves: their seeds are files without their last
// 8 bytes. save(path) writes the whole file.
template <class Save>
void seed_without_checksum(const fs::path& dir, const std::string& name, Save&& save) {
  const fs::path full = dir / (name + ".full");
  save(full);
  std::vector<char> bytes = read_all(full);
  fs::remove(full);
  bytes.resize(bytes.size() - 8);
  write_all(dir / name, bytes);
}

void map_seed(const fs::path& dir, const std::string& name,
              const std::vector<std::pair<map::CellIndex, map::Cell>>& cells) {
  map::TiledTree tree{map::MapGeometry(0.075)};
  for (const auto& [c, v] : cells) tree.set(c, v);
  seed_without_checksum(dir, name, [&](const fs::path& p) { io::save_map(p, tree); });
}

void map3d_seed(const fs::path& dir, const std::string& name,
                const std::vector<map3d::VoxelKey>& hits) {
  map3d::TiledOccupancyMap map;
  for (const map3d::VoxelKey& k : hits) map.update(k, map.params().hit);
  seed_without_checksum(dir, name, [&](const fs::path& p) { io::save_map3d(map, p); });
}

#ifdef BURROW_BAG_SEEDS
// A bag as the simulator records one (ros::BagRecorder): `scans` clouds of a few points, the
// robot moving and turning, the sensor mounted above it.
void bag_seed(const fs::path& path, int scans, const ros::BagTopics& topics) {
  ros::BagRecorder bag(path, topics);
  sensor::Pose mount = sensor::Pose::Identity();
  mount.translation() = Eigen::Vector3d(0.1, 0.0, 0.5);
  for (int k = 0; k < scans; ++k) {
    sensor::PointCloud cloud;
    const float f = static_cast<float>(k);
    cloud.points = {{1.0f + f, 0.0f, -0.5f}, {0.0f, 2.0f, 0.25f}, {-1.5f, -f, 0.0f}};
    // A driver's "no return": the reader skips it.
    if (k == 1) cloud.points.push_back({std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f});
    sensor::Pose body = sensor::Pose::Identity();
    body.translation() = Eigen::Vector3d(0.5 * k, 0.1 * k, 0.0);
    body.rotate(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitZ()));
    bag.write({0.1 * k, &cloud, body, mount});
  }
  bag.close();
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* t : {"map_file_fuzz", "map3d_file_fuzz", "npy_fuzz", "png_fuzz", "mesh_fuzz"}) {
    fs::create_directories(root / t);
  }

  const fs::path m = root / "map_file_fuzz";
  map_seed(m, "empty", {});
  map_seed(m, "one_cell", {{{0, 0}, {0.5f, 0.01f}}});
  map_seed(m, "two_tiles",
           {{{-1, -1}, {1.0f, 0.1f}},
            {{3, 9}, {-2.0f, 0.0f}},
            {{4, 9}, {-2.5f, 0.2f}},
            {{100, -50}, {7.0f, 1e-4f}}});

  const fs::path m3 = root / "map3d_file_fuzz";
  map3d_seed(m3, "empty", {});
  map3d_seed(m3, "one_voxel", {{0, 0, 0}});
  map3d_seed(m3, "two_bricks", {{1, 2, 3}, {1, 2, 3}, {-9, 40, -1}, {-8, 40, -1}});

  const fs::path n = root / "npy_fuzz";
  const float f32[6] = {0.0f, 1.5f, -2.0f, 3.25f, 1e30f, -0.0f};
  io::write_npy(n / "f4_2x3.npy", f32, 2, 3);
  const double f64[4] = {0.5, -1.0, 2.0, 1e-300};
  io::write_npy(n / "f8_2x2.npy", f64, 2, 2);
  const std::uint8_t u8[3] = {0, 1, 255};
  io::write_npy(n / "u1_1x3.npy", u8, 1, 3);
  io::NpyArray i16;
  i16.shape = {2, 1, 2};
  i16.dtype = io::DType::kInt16;
  i16.data.resize(8, std::byte{7});
  io::write_npy(n / "i2_2x1x2.npy", i16);

  const fs::path p = root / "png_fuzz";
  io::RgbImage rgb(3, 2, io::Rgb{10, 20, 30});
  rgb.put(1, 1, io::Rgb{200, 0, 0});
  io::write_png(p / "rgb_3x2.png", rgb);
  io::Gray16Image g;
  g.width = 2;
  g.height = 2;
  g.data = {0, 1000, 65535, 42};
  io::write_png_gray16(p / "gray16_2x2.png", g);

  // The first byte picks the extension (0 obj, 1 stl, 2 ply, 3 dae), as mesh_fuzz reads it.
  const fs::path s = root / "mesh_fuzz";
  write_text(s / "quad.obj",
             std::string(1, '\0') + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
  write_text(s / "tri.stl", std::string(1, '\1') +
                                "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  write_text(s / "tri.ply", std::string(1, '\2') +
                                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 1\n"
                                "property list uchar int vertex_indices\nend_header\n"
                                "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
#ifdef BURROW_BAG_SEEDS
  // bag_fuzz reads with the default options (clouds on /points, poses from map): no_map_frame.bag
  // records its poses from odom instead, so every cloud in it is dropped without a transform.
  const fs::path b = root / "bag_fuzz";
  fs::create_directories(b);
  bag_seed(b / "three_scans.bag", 3, {});
  ros::BagTopics odom_frame;
  odom_frame.map_frame = "odom";
  bag_seed(b / "no_map_frame.bag", 2, odom_frame);
#endif
  std::printf("fuzz_seeds: wrote %s\n", root.c_str());
  return 0;
}
