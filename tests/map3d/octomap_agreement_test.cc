// burrow's 3D map against OctoMap itself (liboctomap 1.9): the same parameters, the same ray
// keys, and the same clouds inserted into an octomap::OcTree giving the same log-odds in every
// voxel. OctoMap's keys are ours plus 2^15 (its key space is centred on 0), 16 bits an axis.

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "burrow/map3d/insert.h"
#include "burrow/map3d/ray.h"
#include "burrow/map3d/tiled_occupancy_map.h"
#include "map3d_test_util.h"
#include "octomap_util.h"

namespace burrow::map3d {
namespace {

using test::octo_key;
using test::our_key;

struct Agreement {
  std::size_t ours = 0;    ///< voxels known in our map
  std::size_t theirs = 0;  ///< voxels known in OctoMap's
  std::size_t same = 0;    ///< known in both with the same float log-odds
  double fraction() const {
    const std::size_t either = ours + theirs - same;  // (same <= voxels known in both)
    return either == 0 ? 1.0 : static_cast<double>(same) / static_cast<double>(either);
  }
};

Agreement compare(const TiledOccupancyMap& map, const octomap::OcTree& tree) {
  Agreement a;
  a.ours = map.known_voxels();
  a.theirs = test::octo_known_voxels(tree);
  map.for_each_known([&](const VoxelKey& k, float v) {
    const octomap::OcTreeNode* node = tree.search(octo_key(k));
    if (node != nullptr && node->getLogOdds() == v) ++a.same;
  });
  return a;
}

TEST(OccupancyParams, DefaultsAreOctoMapsDefaults) {
  const OccupancyParams p;
  const octomap::OcTree tree(0.1);
  EXPECT_EQ(p.hit, tree.getProbHitLog());
  EXPECT_EQ(p.miss, tree.getProbMissLog());
  EXPECT_EQ(p.clamp_min, tree.getClampingThresMinLog());
  EXPECT_EQ(p.clamp_max, tree.getClampingThresMaxLog());
  EXPECT_EQ(p.occupied_threshold, tree.getOccupancyThresLog());
  EXPECT_NEAR(p.hit, 0.8473, 1e-4);
  EXPECT_NEAR(p.miss, -0.4055, 1e-4);
  EXPECT_NEAR(p.clamp_min, -2.0, 1e-4);
  EXPECT_NEAR(p.clamp_max, 3.5110, 1e-4);  // OctoMap's comment rounds it to 3.5
  EXPECT_EQ(p.occupied_threshold, 0.0f);
}

TEST(OctomapAgreement, RayKeysAreComputeRayKeysKeyForKey) {
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  std::size_t rays = 0;
  for (const double res : {0.05, 0.075, 0.1}) {
    const octomap::OcTree tree(res);
    octomap::KeyRay ray;
    for (int n = 0; n < 3000; ++n) {
      Eigen::Vector3f o(u(rng), u(rng), u(rng));
      Eigen::Vector3f e(u(rng), u(rng), u(rng));
      if (n % 4 == 1) e.y() = o.y();                        // in a plane
      if (n % 4 == 2) e = {o.x(), o.y(), e.z()};            // axis-aligned
      if (n % 4 == 3) o.x() = static_cast<float>(res * 7);  // from near a voxel boundary
      ASSERT_TRUE(tree.computeRayKeys({o.x(), o.y(), o.z()}, {e.x(), e.y(), e.z()}, ray));
      std::vector<VoxelKey> theirs;
      for (const auto& k : ray) theirs.push_back(our_key(k));
      std::vector<VoxelKey> ours;
      for_each_ray_key(o, e, res, 1.0 / res, [&](const VoxelKey& k) { ours.push_back(k); });
      ASSERT_EQ(ours, theirs) << "ray " << n << " at " << res;
      ++rays;
    }
  }
  EXPECT_EQ(rays, 9000u);
}

// Clouds from a path of origins, each inserted into both (insertPointCloud with lazy_eval and
// discretize off), compared after every cloud.
void expect_octomap_agreement(double res, double max_range,
                              const std::vector<Eigen::Vector3f>& origins,
                              const std::vector<std::vector<Eigen::Vector3f>>& clouds,
                              const std::string& name) {
  OccupancyParams params;
  params.resolution = res;
  params.max_range = max_range;
  TiledOccupancyMap map(params);
  octomap::OcTree tree(res);
  Agreement a;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    insert_point_cloud(map, origins[c], clouds[c], params);
    const octomap::point3d o(origins[c].x(), origins[c].y(), origins[c].z());
    tree.insertPointCloud(test::octo_cloud(clouds[c]), o, max_range, false, false);
    a = compare(map, tree);
    ASSERT_EQ(a.same, a.ours) << name << ": cloud " << c;
    ASSERT_EQ(a.ours, a.theirs) << name << ": cloud " << c;
  }
  std::printf("%s at %.3f m: %zu voxels, agreement with OctoMap %.6f\n", name.c_str(), res, a.ours,
              a.fraction());
  testing::Test::RecordProperty(name + "_agreement", std::to_string(a.fraction()));
  EXPECT_EQ(a.fraction(), 1.0);
}

TEST(OctomapAgreement, SmallRandomCloudsGiveOctoMapsLogOddsInEveryVoxel) {
  // The short version of the two below (those are labelled slow).
  std::mt19937_64 rng(73);
  std::vector<Eigen::Vector3f> origins;
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3f o(-0.5f + 0.45f * static_cast<float>(c % 2), 0.1f, -0.23f);
    origins.push_back(o);
    clouds.push_back(test::random_cloud(rng, 400, o, 3.0f));
  }
  expect_octomap_agreement(0.1, 2.0, origins, clouds, "small");
  expect_octomap_agreement(0.075, -1.0, origins, clouds, "small_unlimited");
}

TEST(OctomapAgreement, RandomCloudsGiveOctoMapsLogOddsInEveryVoxel) {
  std::mt19937_64 rng(71);
  std::vector<Eigen::Vector3f> origins;
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  for (int c = 0; c < 8; ++c) {
    // Repeated origins clamp voxels at both bounds; negative coordinates cross 0.
    const Eigen::Vector3f o(-2.0f + 0.6f * static_cast<float>(c % 5),
                            0.37f * static_cast<float>(c % 3), -0.41f);
    origins.push_back(o);
    clouds.push_back(test::random_cloud(rng, 2000, o, 4.0f));
  }
  for (const double res : {0.05, 0.075, 0.1}) {
    expect_octomap_agreement(res, 3.0, origins, clouds, "random");
    expect_octomap_agreement(res, -1.0, origins, clouds, "random_unlimited");
  }
}

TEST(OctomapAgreement, TunnelScanGivesOctoMapsLogOddsInEveryVoxel) {
  // A thinned tunnel scan (so the test stays short) from two origins on the axis.
  const auto cloud = test::tunnel_cloud(85, 64);
  const Eigen::Vector3f o = test::tunnel_origin();
  for (const double res : {0.05, 0.1}) {
    expect_octomap_agreement(res, 8.0, {o, o + Eigen::Vector3f(1.3f, 0, 0)}, {cloud, cloud},
                             "tunnel");
  }
}

}  // namespace
}  // namespace burrow::map3d
