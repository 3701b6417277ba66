#pragma once

// A simulated world: a triangle mesh (loaded from a file or generated) with a ray caster, the
// place the robot starts, and the floor queries the robot's motion and the ground truth need.
// Map frame: x, y horizontal, z up, metres.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace burrow::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices, counter-clockwise
};

struct RayHit {
  double distance = 0.0;  ///< along the unit direction
  Eigen::Vector3d point;
  /// Unit geometric normal of the triangle hit, by its winding (counter-clockwise seen from the
  /// side it points to); mesh files do not always wind consistently.
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  std::uint32_t triangle = 0;  ///< index into mesh().triangles
};

/// Where the robot starts: a floor position and a heading.
struct StartPose {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  /// Height of the floor at (x, y). When empty, World fills it in: the lowest surface under
  /// (x, y) with at least kStartHeadroom of free space above it (so not a roof seen from above).
  std::optional<double> z;
};

/// Order-sensitive digest of a mesh (vertex bits and indices), to check that generation is
/// deterministic.
std::uint64_t mesh_hash(const TriangleMesh& mesh);

class World {
 public:
  /// Builds the acceleration structure. Throws std::invalid_argument for an empty mesh or indices
  /// out of range.
  World(std::string name, TriangleMesh mesh, StartPose start);
  static constexpr double kStartHeadroom = 1.0;  ///< metres, see StartPose::z
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const std::string& name() const { return name_; }
  const TriangleMesh& mesh() const { return mesh_; }
  const StartPose& start() const { return start_; }
  Eigen::Vector3d bounds_min() const { return min_; }
  Eigen::Vector3d bounds_max() const { return max_; }

  /// Nearest surface along the unit direction `dir` from `origin`, within (0, max_range].
  std::optional<RayHit> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                double max_range) const;

  /// Many rays at once (same origin), for sensors: hits[k] is the distance along dirs[k], or a
  /// negative number for no hit. Faster than one call per ray.
  void raycast_fan(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3f>& dirs,
                   double max_range, std::vector<float>& distances) const;

  /// The floor under (x, y): the first surface hit by a vertical ray cast down from z_from, if
  /// it lies within max_drop below z_from. The surface below the robot, not the ceiling above.
  std::optional<double> floor_below(double x, double y, double z_from, double max_drop) const;

  /// Replaces the start pose (filling in z as the constructor does).
  void set_start(const StartPose& start);

  /// Bytes held by the mesh and the acceleration structure (approximate for the latter).
  std::size_t memory_bytes() const;

 private:
  struct Accel;
  std::string name_;
  TriangleMesh mesh_;
  StartPose start_;
  Eigen::Vector3d min_, max_;
  std::unique_ptr<Accel> accel_;
};

}  // namespace burrow::sim
