#pragma once

// Mesh worlds from files (COLLADA .dae, .obj, .stl, .ply, read with assimp), brought into the
// map frame (z up, metres), and the automatic choice of where a robot starts on them.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "burrow/sim/world.h"

namespace Assimp {
class Importer;
}  // namespace Assimp

namespace burrow::sim {

/// Which axis of the file points up. Headers (COLLADA `<up_axis>`) are not trusted: either the
/// user says, or kAuto detects it from the geometry (see detect_up_axis).
enum class UpAxis { kAuto, kPlusX, kMinusX, kPlusY, kMinusY, kPlusZ, kMinusZ };

/// "auto", "+x", "-x", "+y", "-y", "+z", "-z" ("x" is "+x"); nothing for anything else.
std::optional<UpAxis> parse_up_axis(std::string_view text);
std::string to_string(UpAxis axis);

struct MeshLoadOptions {
  UpAxis up = UpAxis::kAuto;
  /// Triangles with an area below this (m^2, after the unit is applied) are dropped.
  double min_triangle_area_m2 = 1e-10;
};

/// What load_mesh did, for logs and reports.
struct MeshLoadReport {
  UpAxis up = UpAxis::kPlusZ;      ///< the axis that became +z (detected or given)
  std::size_t triangles_read = 0;  ///< after triangulation, before dropping
  std::size_t degenerate_dropped = 0;
  double unit_scale = 1.0;  ///< metres per file unit (COLLADA `<unit>`), applied
};

/// A mesh file reader that keeps one assimp importer for every file it reads: building an importer
/// (it registers every format assimp has) costs more than reading a small file, about 0.1 s an
/// input under the fuzzer's sanitizers. read() is load_mesh(); nothing of one file stays for the
/// next.
class MeshReader {
 public:
  MeshReader();
  ~MeshReader();
  MeshReader(MeshReader&&) noexcept;
  MeshReader& operator=(MeshReader&&) noexcept;

  TriangleMesh read(const std::string& path, const MeshLoadOptions& options = {},
                    MeshLoadReport* report = nullptr);

 private:
  std::unique_ptr<Assimp::Importer> importer_;
};

/// Reads every mesh of the file with its node transform (the whole chain up to the root, which
/// carries the file's unit), triangulates polygons, drops degenerate triangles and points and
/// lines, merges identical vertices, and rotates so that the chosen up axis becomes +z (a proper
/// rotation: winding and handedness are kept). Throws std::runtime_error naming the file when it
/// is missing, unreadable or has no triangles.
TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& options = {},
                       MeshLoadReport* report = nullptr);

/// The up axis of a mesh whose up is unknown. The axis is the one along which the mesh is
/// thinnest (mines are far wider than high). Its sign: the floor is where the robot stands, so
/// it is the surface nearly perpendicular to the axis (within 14 degrees) at the low end;
/// ceilings of mines are rough or arched, often missing in models, and pillars' tops are small,
/// so nearly flat area in the lower half outweighs that in the upper half when the sign is
/// right. This holds for closed and open meshes, and whichever way the triangles are wound.
/// A tie (within 2 %) goes to the side nearer the mesh's origin (models are made with the floor
/// near height 0), then to +.
UpAxis detect_up_axis(const TriangleMesh& mesh);

/// Rotates the mesh so that `up` becomes +z (kAuto: detect_up_axis). Returns the axis used.
UpAxis orient_up(TriangleMesh& mesh, UpAxis up);

/// Where to start on a mesh world (z up already).
struct StartSearchOptions {
  double near_x = 0.0;  ///< the start is the suitable floor point nearest to this point
  double near_y = 0.0;
  double near_z = 0.0;
  double spacing_m = 0.25;              ///< candidates on a grid of this spacing
  double headroom_m = 1.5;              ///< free height above the floor
  double clear_radius_m = 0.75;         ///< flat floor with headroom all around, this far
  double max_height_step_m = 0.05;      ///< how far the floor around may deviate from the centre
  double max_tilt_deg = 15.0;           ///< of the floor's normal from vertical
  std::size_t max_candidates = 400000;  ///< gives up after this many grid points
};

/// A floor point for the robot: a surface hit by a downward ray, facing up (or down: files wind
/// either way) within max_tilt_deg, with headroom_m of free space above it, and the same around
/// it on a ring of clear_radius_m (floor within max_height_step_m, no wall in between). Of the
/// points of a grid around (near_x, near_y) the one nearest to (near_x, near_y, near_z) wins;
/// in a column with several floors, the lowest counts (the roof of a tunnel seen from above has
/// headroom too). Heading: along the longest free horizontal ray at that point (out into the
/// tunnel, not into a wall). Nothing when no grid point qualifies.
std::optional<StartPose> find_start_pose(const World& world,
                                         const StartSearchOptions& options = {});

/// load_mesh, then a World named after the file's stem, started at `start` when given, else at
/// find_start_pose near the mesh's origin. Throws std::runtime_error naming the file when there
/// is no suitable start.
World load_world_file(const std::string& path, const MeshLoadOptions& options = {},
                      std::optional<StartPose> start = std::nullopt,
                      MeshLoadReport* report = nullptr);

}  // namespace burrow::sim
